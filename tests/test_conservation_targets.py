"""Issue 4's targets on the catalogue's own cases, at full size. Marked slow (a few
seconds to two minutes each on one thread, plus a first compilation)."""
import numpy as np
import pytest

from sphbench import store
from sphbench.catalogue import resolve
from sphbench.report import collisions, rings, rotation
from sphbench.runner import run_case


pytestmark = pytest.mark.usefixtures("one_thread")


def _ds(case):
    res = run_case(case)
    return store.read(res if not hasattr(res, "path") else res.path)


@pytest.mark.slow
def test_elastic_spin_keeps_90_percent_of_L_through_a_turn_with_the_corrected_gradient():
    r = rotation.analyse(_ds(resolve("angular_momentum", "elastic_xsph0_corrected")))
    assert r["turn_completed"]
    assert r["l_retained_one_turn"] >= 0.9
    assert r["angle_at_l_below"] is None


@pytest.mark.slow
def test_elastic_spin_loses_L_with_the_thesis_scheme():
    """The thesis's observation, reproduced: the standard gradient loses the rotation
    before a full turn (L below 90% well before 270 degrees)."""
    r = rotation.analyse(_ds(resolve("angular_momentum", "elastic_xsph0")))
    assert r["l_retained_one_turn"] < 0.9
    assert r["angle_at_l_below"] < 270


@pytest.mark.slow
def test_penalty_collision_conserves_momentum_and_parts_cleanly():
    (r,) = collisions.analyse(_ds(resolve("linear_momentum", "penalty_u0.01c")))
    assert r["momentum_drift"] <= 1e-10
    assert r["separated"]
    # the penalty collision of M_A / M_B = 10 is close to the elastic one
    assert r["momentum_B"] == pytest.approx(r["elastic_B"], abs=0.03)


@pytest.mark.slow
def test_rings_at_half_speed_rebound_intact_with_the_correction_and_fracture_without():
    on = rings.analyse(_ds(resolve("rubber_rings", "half_speed_stress_n6")))
    off = rings.analyse(_ds(resolve("rubber_rings", "half_speed_stress_off")))
    assert on["rebounded"] and not on["fractured"]
    assert off["fractured"]
    assert np.all(np.array(on["fragments"]) == 1)
