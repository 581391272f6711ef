"""Particle counts of A.10 and A.11 against the Appendix's, and the readings their case comments weigh."""
import numpy as np

from sphbench.catalogue import resolve
from sphbench.scene import build_scene

DIAMOND = np.array([[40, 60], [60, 50], [70, 70], [50, 80]], float)


def _counts(name):
    sc = build_scene(resolve(name, "appendix"))
    return {n: int((sc.body == k).sum()) for k, n in enumerate(sc.body_names)}


def test_case_counts():
    assert _counts("hard_precipitate") == {"matrix": 13897, "precipitate": 500}
    assert _counts("fibre_composite") == {"matrix": 4547, "fibre1": 225, "fibre2": 225}


def _edge_distance(p):
    """Signed distance of the points p inside the diamond (positive) from its nearest edge line."""
    c = DIAMOND.mean(axis=0)
    out = []
    for k in range(4):
        a, b = DIAMOND[k], DIAMOND[(k + 1) % 4]
        e = b - a
        n = np.array([-e[1], e[0]]) / np.linalg.norm(e)
        n = n if (c - a) @ n > 0 else -n
        out.append((p - a) @ n)
    return np.min(out, axis=0)


def test_no_reading_of_the_diamond_gives_570():
    g = np.stack(np.meshgrid(np.arange(120.0), np.arange(120.0), indexing="ij"), -1).reshape(-1, 2)
    d = _edge_distance(g)
    tol = 1e-9
    lines = 1 / np.sqrt(5)  # spacing of the lattice lines parallel to an edge (direction (2, -1))
    assert (d > tol).sum() == 481  # open square
    assert (d > -tol).sum() == 521  # closed square
    assert (d > -lines - tol).sum() == 561  # one lattice line further out
    assert (d > -2 * lines - tol).sum() == 605  # two
    # no offset of the edges holds 570: the counts step from 561 to 605
    offsets = np.unique(np.round(-d[(d < 0) & (d > -1.0)], 12))
    assert {int((d > -o - tol).sum()) for o in offsets} | {521} == {521, 561, 605}
    # the Appendix's total is this lattice's: 120 x 120 less the notch's 3
    assert 13827 + 570 == 120 * 120 - 3


def test_appendix_fibre_counts_fit_no_plain_lattice():
    total = 4577 + 2 * 220
    plates = [(nx, ny, notch) for nx in range(90, 111) for ny in range(40, 61) for notch in range(7)
              if nx * ny - notch == total]
    assert plates == [(93, 54, 5)]  # not the Appendix's 100 x 50
    # both figures come out with fibres of 5 x 44 cut from the matrix as 5 x 42 holes: 20 points in both bodies
    assert 100 * 50 - 3 - 2 * 5 * 42 == 4577 and 5 * 44 == 220
    assert total - (100 * 50 - 3) == 2 * 2 * 5
