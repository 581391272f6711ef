"""The XSPH eps sweep of the A.2 wall bounce: the particle-disorder measure by hand, and the sweep's report keys."""
import json

import numpy as np
import pytest

from sphbench.catalogue import resolve
from sphbench.report import report_case
from sphbench.report.contact_analysis import non_affine_rms
from sphbench.runner import run_case
from sphbench.sweep import expand


def test_non_affine_rms_by_hand():
    # four corners of a square; a checkerboard displacement d (+d, -d, +d, -d along x)
    # is the bilinear mode x*y, orthogonal to every affine map on these points, so the
    # whole of it is left over: RMS = d
    x0 = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    d = 0.1
    u = np.array([[d, 0.0], [-d, 0.0], [d, 0.0], [-d, 0.0]])
    c, s = np.cos(0.5), np.sin(0.5)
    A = np.array([[c, -s], [s, c]]) @ np.array([[1.2, 0.1], [0.1, 0.9]])  # rotation after a strain
    b = np.array([3.0, -2.0])
    assert non_affine_rms(x0, x0 @ A.T + b) == pytest.approx(0.0, abs=1e-12)
    assert non_affine_rms(x0, x0 @ A.T + b + u) == pytest.approx(d, rel=1e-12)
    # one particle of a 3 x 3 lattice moved by d along y: the fit takes part of it,
    # the rest is the residual of the projection, worked out here from the normal
    # equations (the affine basis 1, x, y is orthogonal on this lattice)
    g = np.array([[i, j] for i in (-1.0, 0.0, 1.0) for j in (-1.0, 0.0, 1.0)])
    k = 8  # the corner (1, 1)
    v = np.zeros_like(g)
    v[k, 1] = d
    # the y residual: e_k - P e_k with P = 1/9 + x x^T / 6 + y y^T / 6 (sums of x^2, y^2 are 6)
    e = np.zeros(9)
    e[k] = 1.0
    P = np.ones((9, 9)) / 9 + np.outer(g[:, 0], g[:, 0]) / 6 + np.outer(g[:, 1], g[:, 1]) / 6
    expect = d * np.sqrt(((e - P @ e) ** 2).mean())
    assert non_affine_rms(g, g + v) == pytest.approx(expect, rel=1e-12)
    assert expect == pytest.approx(d * np.sqrt((1 - 1 / 9 - 2 / 6) / 9), rel=1e-12)


def test_sweep_points():
    _, pts = expand("xsph_eps")
    assert [p.case.physics.xsph.eps for p in pts] == [0.0, 0.1, 0.25, 0.5]
    assert {p.case.name for p in pts} == {"wall_bounce"}


@pytest.mark.slow
@pytest.mark.usefixtures("one_thread")
def test_wall_bounce_report_reads_the_sweep(tmp_path):
    # the whole case: 600 steps of 587 particles, about a second a run on one thread
    for v in ("no_xsph", "xsph"):
        assert run_case(resolve("wall_bounce", v)).status == "complete"
    for p in expand("xsph_eps")[1]:
        assert run_case(p.case).status == "complete"
    pdf, js = report_case("wall_bounce", tmp_path)
    assert pdf.stat().st_size > 1000
    data = json.loads(js.read_text())
    # the variants' keys as before
    assert set(data["restitution"]) == {"no_xsph", "xsph"}
    assert data["xsph_eps"] == [0.0, 0.1, 0.25, 0.5]
    for k in ("restitution_vs_eps", "min_gap_vs_eps", "penetration_vs_eps", "disorder_vs_eps"):
        assert len(data[k]) == 4, k
    # eps 0 builds no XSPH term: the same run as the variant without XSPH
    assert data["restitution_vs_eps"][0] == data["restitution"]["no_xsph"]
    assert data["disorder_vs_eps"][0] == data["variants"]["no_xsph"]["disorder"]
    assert data["restitution_vs_eps"][3] == pytest.approx(data["restitution"]["xsph"], rel=1e-12)
    # the thesis's directions (3.3.1): more smoothing, less disorder, less energy kept
    dis, e = data["disorder_vs_eps"], data["restitution_vs_eps"]
    assert all(a > b for a, b in zip(dis, dis[1:]))
    assert all(a >= b for a, b in zip(e, e[1:]))
    assert all(n == 0 for n in data["particles_left_behind_vs_eps"])
