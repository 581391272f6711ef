"""A 3D column array under an indenter gives the same numbers, to the bit, on one and two threads
(contact forces in gather form, neighbour rows in a fixed order, components of the kernel mask)."""
import numba
import numpy as np
import pytest

from sphbench import catalogue
from sphbench.integrate import Simulation


def _columns():
    """2 x 2 columns of 2 x 2 x 6 at mu 0.2 under a sphere cap R 4 whose lowest layer starts
    R_contact above their tops (touching), pressed at 0.05 for about 30 steps."""
    over = {
        "bodies": {
            "columns": {"geometry": {"shape": {"size": [2.0, 2.0, 6.0]}},
                        "array": {"count": [2, 2, 1], "mu": 0.2}},
            "indenter": {"geometry": {"lattice_offset": [0.51, 0.51, 0.5],
                                      "shape": {"centre": [2.01, 2.01, 9.5], "radius": 4.0},
                                      "subtract": [{"kind": "box", "origin": [-10.0, -10.0, 9.0],
                                                    "size": [30.0, 30.0, 10.0]}]}},
        },
        "conditions": {"0": {"velocity": [0.0, 0.0, -0.05], "schedule": [[0.0, 1.0], [100.0, 1.0]]}},
        "time": {"t_end": 12.0},
        "output": {"frames": 2, "diagnostics_every": 1},
    }
    return catalogue.resolve("tbc", "appendix", over)


def _run(threads):
    numba.set_num_threads(threads)
    try:
        sim = Simulation(_columns())
        res = sim.run(None)
    finally:
        numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return res, sim


@pytest.mark.slow
def test_column_array_is_the_same_on_one_and_two_threads():
    (r1, s1), (r2, s2) = _run(1), _run(2)
    assert r1.status == r2.status == "complete"
    assert r1.rebuilds > 1  # the lists were rebuilt on moved positions
    # the indenter has touched: a contact force on it
    assert np.abs(r1.dataset.force_indenter_z.values).max() > 0.0
    for var in ("position", "velocity", "stress", "density"):
        np.testing.assert_array_equal(r1.dataset[var].values, r2.dataset[var].values)
    np.testing.assert_array_equal(s1.state.extra["c_nrm"], s2.state.extra["c_nrm"])
