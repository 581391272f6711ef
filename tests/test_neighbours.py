import numpy as np
import pytest

from sphbench import neighbours as nb


@pytest.mark.parametrize("dim,n,box", [(2, 400, 15.0), (3, 300, 8.0)])
def test_against_brute_force(dim, n, box):
    rng = np.random.default_rng(3)
    x = rng.uniform(0, box, (n, dim))
    body = rng.integers(0, 3, n)
    mask = np.array([[1, 1, 0], [1, 1, 0], [0, 0, 1]], bool)
    start, idx = nb.build(x, body, mask, 2.3)
    ref = nb.brute_force(x, body, mask, 2.3)
    for i in range(n):
        got = idx[start[i]:start[i + 1]]
        assert len(set(got)) == len(got)
        np.testing.assert_array_equal(np.sort(got), ref[i])


def test_lattice_counts():
    # square lattice, cutoff 3: interior particles see the 24 lattice points with 0 < r < 3
    # (1 + 4 + 4 + 4 + 8 + 4 = 25 points with a^2 + b^2 <= 8, less the particle itself)
    g = np.arange(12.0)
    x = np.stack(np.meshgrid(g, g), -1).reshape(-1, 2)
    start, idx = nb.build(x, np.zeros(len(x), np.int64), np.ones((1, 1), bool), 3.0)
    centre = np.flatnonzero((x[:, 0] == 6) & (x[:, 1] == 6))[0]
    assert start[centre + 1] - start[centre] == 24


def test_max_displacement():
    a = np.zeros((3, 2))
    b = a.copy()
    b[1] = [3.0, 4.0]
    assert nb.max_displacement(b, a) == pytest.approx(5.0)


@pytest.mark.parametrize("dim", [2, 3])
def test_sparse_set_matches_brute_force_without_a_dense_grid(dim):
    """Two clusters far apart (an escaped particle does the same) would need a cell
    array of 10^9 entries in 3D: the build searches the sorted cell numbers instead,
    with the same list as brute force, in bounded memory."""
    rng = np.random.default_rng(5)
    x = np.concatenate([rng.uniform(0, 6, (150, dim)), rng.uniform(0, 6, (150, dim)) + 3000.0])
    body = np.zeros(len(x), np.int64)
    mask = np.ones((1, 1), bool)
    start, idx = nb.build(x, body, mask, 2.3)
    ref = nb.brute_force(x, body, mask, 2.3)
    for i in range(len(x)):
        np.testing.assert_array_equal(np.sort(idx[start[i]:start[i + 1]]), ref[i])


@pytest.mark.parametrize("dim,n,box", [(2, 400, 15.0), (3, 300, 8.0)])
def test_split_rows_hold_the_same_pairs_and_mirror_each_other(dim, n, box):
    """build_split: row i is [lower | upper], the same set as build's row; every pair is
    upper in exactly one of its two rows, and each lower entry points (mirror) at the
    pair's upper entry in the other row."""
    rng = np.random.default_rng(4)
    x = rng.uniform(0, box, (n, dim))
    body = rng.integers(0, 3, n)
    mask = np.array([[1, 1, 0], [1, 1, 0], [0, 0, 1]], bool)
    start, idx, mid, mir = nb.build_split(x, body, mask, 2.3)
    ref = nb.brute_force(x, body, mask, 2.3)
    s0, i0 = nb.build(x, body, mask, 2.3)
    np.testing.assert_array_equal(s0, start)
    np.testing.assert_array_equal(i0, idx)  # the same rows, in the same order
    upper = set()
    for i in range(n):
        np.testing.assert_array_equal(np.sort(idx[start[i]:start[i + 1]]), ref[i])
        np.testing.assert_array_equal(mir[mid[i]:start[i + 1]], np.arange(mid[i], start[i + 1]))
        upper |= {(i, int(j)) for j in idx[mid[i]:start[i + 1]]}
        for q in range(start[i], mid[i]):
            j, k = idx[q], mir[q]
            assert mid[j] <= k < start[j + 1] and idx[k] == i
    pairs = {(i, int(j)) for i in range(n) for j in ref[i]}
    assert len(upper) == len(pairs) // 2 > 0
    assert all((j, i) not in upper for i, j in upper)  # upper in one row only


@pytest.mark.parametrize("dim", [2, 3])
def test_components_keep_the_rows_of_one_grid(dim):
    """Bodies the mask never pairs (here 0-1, 2-3 and 4 alone) get a grid each: the rows
    are those of the one grid over all bodies with the other components' entries left
    out, entry for entry (so sums over them are the same to the bit)."""
    rng = np.random.default_rng(5)
    n = 600
    x = rng.uniform(0, 10.0, (n, dim))
    body = rng.integers(0, 5, n)
    mask = np.zeros((5, 5), bool)
    for a, b in ((0, 0), (0, 1), (1, 1), (2, 2), (2, 3), (3, 3), (4, 4)):
        mask[a, b] = mask[b, a] = True
    start, idx, mid, mir = nb.build_split(x, body, mask, 2.1)
    ref = nb.build_split(x, body, np.ones((5, 5), bool), 2.1)
    comp = np.array([0, 0, 1, 1, 2])[body]
    for i in range(n):
        row = ref[1][ref[0][i]:ref[0][i + 1]]
        keep = comp[row] == comp[i]
        np.testing.assert_array_equal(idx[start[i]:start[i + 1]], row[keep])
        # the split point: the lower part keeps its entries of the same component
        lower = row[: ref[2][i] - ref[0][i]]
        assert mid[i] - start[i] == np.count_nonzero(comp[lower] == comp[i])
    for i in range(n):  # each lower entry's mirror is the pair's upper entry in the other row
        for q in range(start[i], mid[i]):
            j = idx[q]
            assert mid[j] <= mir[q] < start[j + 1] and idx[mir[q]] == i


def test_split_rows_refuse_an_asymmetric_mask():
    x = np.zeros((2, 2))
    with pytest.raises(ValueError, match="symmetric"):
        nb.build_split(x, np.array([0, 1]), np.array([[1, 1], [0, 1]], bool), 1.0)


def test_auto_skin_grows_only_when_the_lists_last_a_few_steps():
    """kernel.skin = 'auto': 0.15 spacings to start; a fast body (lists rebuilt every
    step or two) widens it by half per short-lived list, up to 1.0; a slow one keeps it."""
    from sphbench.integrate import AUTO_SKIN, Simulation
    from tests.helpers import block_case

    slow = Simulation(block_case(6, 6, velocity=[1e-6, 0.0], steps=40))
    fast = Simulation(block_case(6, 6, velocity=[0.05, 0.0], steps=40))
    for sim in (slow, fast):
        assert sim.auto_skin and sim.skin == pytest.approx(AUTO_SKIN["start"])
        sim.run()
    assert slow.skin == pytest.approx(AUTO_SKIN["start"])
    assert AUTO_SKIN["start"] < fast.skin <= AUTO_SKIN["max"]
    fixed = Simulation(block_case(6, 6, velocity=[0.05, 0.0], steps=40, kernel={"skin": 0.3}))
    fixed.run()
    assert fixed.skin == pytest.approx(0.3)


def test_auto_skin_shrinks_back_when_the_lists_last_long():
    """After a fast phase has widened the skin, a slow motion (lists that would last about
    100 steps) narrows it back, step by step, towards its start; the narrower lists still
    hold every pair within the support (the run's forces are checked by the other tests)."""
    from sphbench.integrate import AUTO_SKIN, STATUS_REBUILD, Simulation
    from tests.helpers import block_case

    sim = Simulation(block_case(6, 6, velocity=[0.05, 0.0], steps=40))
    sim.run()
    grown = sim.skin
    assert grown > 1.4 * AUTO_SKIN["start"]
    diag = np.zeros((1000, len(sim.diag_cols)))
    sim.advance(1, np.inf, diag)
    dt = diag[0, sim.diag_cols.index("dt")]
    sim.state.v[:] = [0.5 * AUTO_SKIN["start"] / (100 * dt), 0.0]  # half the start skin in 100 steps
    sizes = []
    for _ in range(600):
        done, _, code, _ = sim.advance(1, np.inf, diag)
        if code == STATUS_REBUILD:
            sim.rebuild()
            sizes.append(sim.skin)
    assert sizes and sizes[-1] < grown and sizes == sorted(sizes, reverse=True)
    assert sizes[-1] >= AUTO_SKIN["start"] - 1e-12


def test_auto_skin_follows_the_product_of_a_lists_life_and_its_skin():
    """Revision 2.7 (integrate.AUTO_SKIN): at the start skin the bounds are lives of 12 and 48
    steps; at any skin the skin narrows once L s > 7.2 (steps times spacings) and grows only
    while L < 12 and L s < 3.2, so a skin grown to 1.0 narrows after a list of 20 steps."""
    from sphbench.integrate import AUTO_SKIN, Simulation
    from tests.helpers import block_case

    sim = Simulation(block_case(6, 6, steps=4, spacing=0.5))
    sim.rebuild()
    sp = sim.case.spacing

    def after(skin, life):  # the skin the next rebuild picks after a list of `life` steps at `skin`
        sim.skin, sim._since_build = skin * sp, life
        sim.rebuild()
        return sim.skin / sp

    g, s0 = AUTO_SKIN["grow"], AUTO_SKIN["start"]
    assert after(s0, 11) == pytest.approx(g * s0)  # L < 12: grows
    assert after(s0, 30) == pytest.approx(s0)  # 12 <= L <= 48: kept
    assert after(s0, 49) == pytest.approx(s0)  # L s > 7.2, but already the least skin
    assert after(1.0, 20) == pytest.approx(1.0 / g)  # L s = 20 > 7.2: narrows (revision 2.6 kept it)
    assert after(1.0, 7) == pytest.approx(1.0)  # L s = 7: kept
    assert after(0.5, 10) == pytest.approx(0.5)  # L < 12 but L s = 5 > 3.2: kept, not grown
    assert after(0.5, 6) == pytest.approx(0.5 * g)  # L s = 3: grows
    assert after(0.5, 15) == pytest.approx(0.5 / g)  # L s = 7.5: narrows
    assert after(1.0, 2) == pytest.approx(AUTO_SKIN["max"])  # grows, but not past the largest


@pytest.mark.parametrize("dim", [2, 3])
def test_counts_are_the_row_lengths(dim):
    rng = np.random.default_rng(11)
    x = rng.uniform(0, 8.0, (500, dim))
    body = rng.integers(0, 3, 500)
    mask = np.array([[0, 1, 1], [1, 0, 0], [1, 0, 1]], bool)
    start, _ = nb.build(x, body, mask, 1.7)
    np.testing.assert_array_equal(nb.counts(x, body, mask, 1.7), np.diff(start))
