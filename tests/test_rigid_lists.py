"""The kernel list without the pairs inside rigidly moved members (scene.rigid_members,
Simulation.list_mask) and the contact zones' boxes (contact.tangent_frames3): both leave
out only work that adds exactly zero, so a run gives the same numbers to the bit."""
import numpy as np
import pytest

from sphbench import catalogue
from sphbench.integrate import Simulation
from sphbench.physics import contact as C
from sphbench.scene import rigid_members
from tests.helpers import block_case, tbc_coarse

pytestmark = pytest.mark.usefixtures("one_thread")


def _run(sim, steps):
    sim.rebuild()
    diag = np.zeros((steps + 2, len(sim.diag_cols)))
    done = 0
    while done < steps:
        d, _, code, _ = sim.advance(steps - done, np.inf, diag[done:])
        done += d
        if code == 1:
            sim.rebuild()
        else:
            assert code == 0
    return diag[:done]


def test_the_tbc_indenter_is_rigid_and_the_columns_are_not():
    sim = Simulation(catalogue.resolve("tbc", "appendix", tbc_coarse(0.3)))
    sc = sim.scene
    rigid = rigid_members(sc)
    ind = sc.body_names.index("indenter")
    assert rigid[ind] and rigid.sum() == 1  # the 9 columns are held at their base only
    assert not sim.list_mask[ind, ind] and sim.list_mask[0, 0]
    sim.rebuild()
    start = sim.nlist[0]
    rows = np.diff(start)
    assert (rows[sc.body == ind] == 0).all() and (rows[sc.body != ind] > 0).all()


def test_a_partly_held_or_bonded_body_keeps_its_pairs():
    # a block held only on one side, and one held whole but bonded to a free block
    side = block_case(6, 6, conditions=[{"body": "b", "select": {"side": "bottom", "count": 2},
                                         "velocity": [0.0, 0.01]}])
    assert not rigid_members(Simulation(side).scene).any()
    whole = block_case(4, 4, conditions=[{"body": "b", "velocity": [0.0, 0.01]}])
    assert rigid_members(Simulation(whole).scene).all()
    two = block_case(4, 4, extra={"bodies": [
        {"name": "a", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [4, 4]}}},
        {"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 4], "size": [4, 4]}}}]},
        conditions=[{"body": "b", "velocity": [0.0, 0.01]}])
    sc = Simulation(two).scene
    assert sc.kernel_mask[0, 1]  # the two blocks are bonded through the kernel
    assert not rigid_members(sc).any()


def test_leaving_out_the_rigid_pairs_changes_no_number():
    """The coarse tbc array with friction, 240 steps with the indenter's inner pairs left out
    and with them in: every state array and every diagnostic equal to the bit."""
    runs = []
    for prune in (True, False):
        sim = Simulation(catalogue.resolve("tbc", "appendix", tbc_coarse(0.3)))
        if not prune:
            sim.rigid[:] = False
            sim.list_mask = np.array(sim.scene.kernel_mask, bool)
        diag = _run(sim, 240)
        runs.append((sim, diag))
    (a, da), (b, db) = runs
    assert a.pairs < b.pairs
    assert np.abs(da[:, a.diag_cols.index("force_indenter_z")]).max() > 0  # in contact
    np.testing.assert_array_equal(da, db)
    for k in ("x", "v", "S", "P", "rho", "acc"):
        np.testing.assert_array_equal(getattr(a.state, k), getattr(b.state, k))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_a_zones_box_holds_the_zone(seed):
    """Points inside the zone of a particle with one, two or three random normals (the
    intersection of their cubes, zone_force3's test) lie inside its box, and the box is
    the cube's own extent for a lattice-aligned normal."""
    rng = np.random.default_rng(seed)
    R, dx = 1.0, 1.0
    for nn0 in (1, 2, 3):
        nrm = np.zeros((1, 3, 3))
        for q in range(nn0):
            v = rng.normal(size=3)
            nrm[0, q] = v / np.linalg.norm(v)
        nn = np.array([nn0])
        tan = np.zeros((1, 3, 6))
        box = np.zeros((1, 3))
        C.tangent_frames3(nrm, nn, tan, box, R, dx)
        pts = rng.uniform(-2.0, 2.0, size=(20000, 3))
        inside = np.ones(len(pts), bool)
        for q in range(nn0):
            n, t1, t2 = nrm[0, q], tan[0, q, :3], tan[0, q, 3:]
            inside &= (np.abs(pts @ n) < R) & (np.abs(pts @ t1) < dx) & (np.abs(pts @ t2) < dx)
        assert inside.sum() > 50
        assert (np.abs(pts[inside]) < box[0]).all()
    nrm = np.zeros((1, 3, 3))
    nrm[0, 0] = (0.0, 0.0, 1.0)
    box = np.zeros((1, 3))
    C.tangent_frames3(nrm, np.array([1]), np.zeros((1, 3, 6)), box, 1.0, 1.0)
    np.testing.assert_allclose(box[0], [1.0, 1.0, 1.0], rtol=0, atol=1e-8)
