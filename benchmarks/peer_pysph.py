"""Peer comparison: PySPH's elastic-solid scheme on its rubber-rings example
against sphbench on the same particles, physics and number of steps.

    python benchmarks/peer_pysph.py --threads 1 --steps 100
    python benchmarks/peer_pysph.py --threads 2 --steps 100

Optional tool: needs PySPH (see benchmarks/README.md for the install recipe);
neither the package nor the tests import it. It

1. sets up ``pysph.examples.solid_mech.rings`` (ElasticSolidsScheme: cubic
   spline, h = 1.5 dx, continuity, Hooke + Jaumann rate, isothermal EOS,
   Monaghan viscosity, XSPH, artificial stress n = 4; EPEC integrator; dt 1e-8)
   with ``--openmp`` for 2 threads and without it for 1,
2. writes sphbench's equivalent spec as a dict (two ``ring`` bodies on the same
   lattice, same material, velocities, kernel and terms; the rings meet through
   the kernel, as in the example, where both rings are one particle array) and
   checks that its particles are the example's, position by position,
3. compiles and warms up both, then times ``--repeats`` runs of ``--steps`` steps
   of each, alternating the two codes so that a change in machine load hits both,
4. prints both median throughputs (particle-steps per second) and, on the last
   line, ``ratio=<sphbench over PySPH>`` (median over median).

``--check`` times nothing: it puts both codes in one non-trivial state (smooth
velocity, density and stress fields on the example's particles) and compares
their rates of change particle by particle, so a term that does not match shows.

A PySPH step (EPEC predictor-corrector) evaluates the equations twice; a
sphbench step evaluates them once. The ratio is per step, as the issue asks;
a line before it gives the ratio per force evaluation as well. PySPH is timed
through ``integrator.step``, the body of ``Solver.solve``'s loop without its
output and progress bookkeeping; sphbench through ``Simulation.advance``, with
its neighbour lists rebuilt when the skin asks (as ``sphbench bench`` does).
"""
from __future__ import annotations

import argparse
import math
import os
import statistics
import sys
import tempfile
import time


def parse():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--threads", type=int, choices=(1, 2), default=1,
                    help="1: PySPH serial, sphbench on 1 numba thread; 2: PySPH --openmp "
                         "(OMP_NUM_THREADS=2), sphbench on 2 numba threads")
    ap.add_argument("--steps", type=int, default=100, help="steps per timed repeat (both codes)")
    ap.add_argument("--repeats", type=int, default=5, help="timed repeats per code; medians are reported")
    ap.add_argument("--warmup", type=int, default=3, help="untimed steps after compilation (both codes)")
    ap.add_argument("--dt", type=float, default=1e-8, help="time step (the example's and the issue's: 1e-8)")
    ap.add_argument("--phases", action="store_true",
                    help="also print sphbench's time per step by phase (sphbench.bench.phase_split) after the timing")
    ap.add_argument("--check", action="store_true",
                    help="instead of timing: put both codes in the same non-trivial state (velocity, density "
                         "and stress fields) and compare their rates of change, particle by particle")
    ap.add_argument("--nominal-alpha", action="store_true",
                    help="give sphbench the example's alpha as is; by default alpha is scaled so that the "
                         "viscous pair term equals PySPH's (see below)")
    ap.add_argument("--skin", type=float, default=None,
                    help="sphbench's Verlet skin in spacings (kernel.skin; default: the spec default)")
    return ap.parse_args()


ARGS = parse()
# the OpenMP runtime reads this when it starts: set before anything loads it
os.environ["OMP_NUM_THREADS"] = str(ARGS.threads)

import numpy as np  # noqa: E402


# ------------------------------------------------------------------ PySPH
def rings_app():
    """The example's Application class. Its create_particles ends with a print of
    pa.G, pa.E, pa.nu ("%g" of one-element arrays), which NumPy 2 refuses
    (TypeError: only 0-dimensional arrays can be converted to Python scalars).
    Where that happens, the same set-up is run with that print left out: the lines
    below are the example's create_particles, unchanged otherwise."""
    from pysph.examples.solid_mech import rings

    class Rings(rings.Rings):
        def create_particles(self):
            try:
                return super().create_particles()
            except TypeError:
                pass
            numpy = np
            spacing = self.spacing
            x, y = numpy.mgrid[-self.ro:self.ro:self.dx, -self.ro:self.ro:self.dx]
            x = x.ravel()
            y = y.ravel()
            d = (x * x + y * y)
            ro = self.ro
            ri = self.ri
            keep = numpy.flatnonzero((ri * ri <= d) * (d < ro * ro))
            x = x[keep]
            y = y[keep]
            x = numpy.concatenate([x - spacing, x + spacing])
            y = numpy.concatenate([y, y])
            dx = self.dx
            hdx = self.hdx
            m = numpy.ones_like(x) * dx * dx
            h = numpy.ones_like(x) * hdx * dx
            rho = numpy.ones_like(x)
            kernel = rings.CubicSpline(dim=2)
            self.wdeltap = kernel.kernel(rij=dx, h=self.h)
            pa = rings.get_particle_array_elastic_dynamics(
                name="solid", x=x + spacing, y=y, m=m,
                rho=rho, h=h, constants=dict(
                    wdeltap=self.wdeltap, n=4, rho_ref=self.rho0,
                    E=self.E, nu=self.nu))
            u_f = 0.059
            pa.u = pa.cs * u_f * (2 * (x < 0) - 1)
            return [pa]

    return Rings


def pysph_setup(threads: int, dt: float, outdir: str):
    from compyle.config import get_config

    get_config().use_openmp = threads > 1
    app = rings_app()(output_dir=outdir)
    argv = ["-q", "--disable-output", "-d", outdir, "--timestep", repr(dt)]
    argv.append("--openmp" if threads > 1 else "--no-openmp")
    t0 = time.perf_counter()
    app.setup(argv)  # builds (or loads from ~/.pysph) the generated Cython extension
    setup_s = time.perf_counter() - t0
    assert get_config().use_openmp == (threads > 1), "PySPH did not take the OpenMP setting"
    return app, setup_s


class PySPHRun:
    def __init__(self, app):
        self.app = app
        self.solver = app.solver
        self.integ = app.solver.integrator
        self.dt = float(self.solver.dt)
        self.t = 0.0
        self.integ.initial_acceleration(self.t, self.dt)  # as Solver.solve does first

    def steps(self, n: int) -> float:
        # the body of Solver.solve's loop, without its output and progress checks
        t0 = time.perf_counter()
        for _ in range(n):
            self.integ.step(self.t, self.dt)
            self.t += self.dt
        return time.perf_counter() - t0


# ------------------------------------------------------------------ sphbench
def sphbench_spec(app, steps: int, dt: float, nominal_alpha: bool, skin: float | None = None) -> tuple[dict, dict]:
    """The example's set-up as a sphbench spec dict (and notes on how it maps)."""
    from pysph.sph.solid_mech.basic import get_speed_of_sound

    scheme = app.scheme
    E, nu, rho0, dx, hdx = app.E, app.nu, app.rho0, app.dx, app.hdx
    # PySPH's sound speed (used by its viscosity and to set the impact speed) is
    # the bulk one, sqrt(K / rho0); sphbench's is the longitudinal one,
    # sqrt((K + 4G/3) / rho0). The Monaghan term is -alpha c_ab mu_ab + beta mu_ab^2,
    # so alpha * c_bulk / c_long gives sphbench the same viscous pair term.
    c_pysph = float(get_speed_of_sound(E, nu, rho0))
    K = E / (3 * (1 - 2 * nu))
    G = E / (2 * (1 + nu))
    c_sph = math.sqrt((K + 4.0 * G / 3.0) / rho0)
    alpha = scheme.alpha if nominal_alpha else scheme.alpha * c_pysph / c_sph
    u0 = 0.059 * c_pysph  # the example: u = cs * u_f, towards each other
    s = app.spacing
    ring = lambda name, cx, u: {  # noqa: E731
        "name": name,
        "velocity": [u, 0.0],
        # the example's lattice: mgrid from -ro in steps of dx, centred on the ring
        # centre (a lattice point), kept where ri^2 <= r^2 < ro^2
        "geometry": {"shape": {"kind": "ring", "centre": [cx, 0.0], "outer": app.ro, "inner": app.ri},
                     "lattice_offset": [cx, 0.0]},
        "material": {"E": E, "nu": nu, "rho": rho0},
    }
    spec = {
        "name": "peer_pysph_rings",
        "description": "PySPH's solid_mech/rings example as a sphbench spec (benchmarks/peer_pysph.py)",
        "dimension": 2,
        "spacing": dx,
        "kernel": {"kind": "cubic_spline", "h_over_dx": hdx, **({"skin": skin} if skin is not None else {})},
        # the example shifts both rings by +spacing: centres at 0 and 2 * spacing
        "bodies": [ring("left", 0.0, u0), ring("right", 2.0 * s, -u0)],
        # one particle array in PySPH: standard SPH interaction between the rings
        "interactions": [{"bodies": ["left", "right"], "mode": "kernel"}],
        "physics": {
            "viscosity": {"alpha": alpha, "beta": scheme.beta},
            "xsph": {"eps": scheme.xsph_eps},
            "artificial_stress": {"n": 4.0, "eps": scheme.artificial_stress_eps, "pairs": "all"},  # Gray et al.'s form, as PySPH's
        },
        "time": {"dt": dt, "steps": steps},
        "output": {"frames": 1},
    }
    # The example's lattice test runs on mgrid values (-ro + k dx in floating point),
    # so 4 points per ring that lie exactly on the outer circle (lattice offsets
    # (-64,-48), (-64,48), (-48,-64), (48,-64) dx) pass d < ro^2 by rounding, while
    # their mirror images do not: 8796 particles per ring where the exact rule
    # 60 <= r/dx < 80 gives 8792. sphbench's ring applies the exact rule, so those
    # points are added as one-particle bodies (discs of radius dx/4 centred on
    # them, same material and velocity, kernel interaction with everything), which
    # makes the particle set the example's, position by position.
    from sphbench.geometry import body_points
    from sphbench.spec import Geometry

    pa = app.particles[0]
    xp = np.stack([pa.x, pa.y], axis=1)
    kp = {tuple(k) for k in np.round(xp / dx).astype(np.int64).tolist()}
    ks = set()
    for b in spec["bodies"]:
        pts = body_points(Geometry.model_validate(b["geometry"]), dx, 2)
        ks |= {tuple(k) for k in np.round(pts / dx).astype(np.int64).tolist()}
    if ks - kp:
        raise SystemExit(f"sphbench's rings hold {len(ks - kp)} points that the example does not")
    for k, (i, j) in enumerate(sorted(kp - ks)):
        c = [i * dx, j * dx]
        u = u0 if c[0] < s else -u0  # the left ring moves right
        spec["bodies"].append({
            "name": f"rim{k}", "velocity": [u, 0.0],
            "geometry": {"shape": {"kind": "disc", "centre": c, "radius": 0.25 * dx}, "lattice_offset": c},
            "material": {"E": E, "nu": nu, "rho": rho0},
        })
    notes = {"rim_particles": len(kp - ks), "c_pysph_bulk": c_pysph, "c_sphbench_longitudinal": c_sph, "alpha_pysph": scheme.alpha,
             "alpha_sphbench": alpha, "beta": scheme.beta, "xsph_eps": scheme.xsph_eps,
             "art_stress_eps": scheme.artificial_stress_eps, "u0": u0}
    return spec, notes


class SphbenchRun:
    def __init__(self, case):
        from sphbench.integrate import Simulation

        self.sim = Simulation(case)
        self.sim.rebuild()
        self.diag = np.zeros((1, len(self.sim.diag_cols)))

    def steps(self, n: int) -> float:
        # the loop of sphbench.bench.bench_case: advance, rebuilding the lists when asked
        sim = self.sim
        if self.diag.shape[0] < n:
            self.diag = np.zeros((n, len(sim.diag_cols)))
        todo = n
        t0 = time.perf_counter()
        while todo > 0:
            done, sim.t, code, sim.amax = sim.advance(todo, np.inf, self.diag)
            todo -= done
            if code == 1:
                sim.rebuild()
            elif code == 2:
                raise RuntimeError("sphbench went unstable during the benchmark")
        return time.perf_counter() - t0


def same_particles(app, scene) -> float:
    """Largest distance between a PySPH particle and its sphbench counterpart
    (both sorted by position); raises if the counts differ."""
    pa = app.particles[0]
    xp = np.stack([pa.x, pa.y], axis=1)
    xs = scene.x
    if len(xp) != len(xs):
        raise SystemExit(f"particle counts differ: PySPH {len(xp)}, sphbench {len(xs)}")
    key = lambda p: np.lexsort((np.round(p[:, 1] / 1e-7), np.round(p[:, 0] / 1e-7)))  # noqa: E731
    a, b = xp[key(xp)], xs[key(xs)]
    vp = np.stack([pa.u, pa.v], axis=1)[key(xp)]
    vs = scene.v[key(xs)]
    dv = float(np.abs(vp - vs).max())
    if dv > 1e-9 * max(1.0, float(np.abs(vp).max())):
        raise SystemExit(f"initial velocities differ by up to {dv:g}")
    return float(np.abs(a - b).max())


def check(app, spec) -> int:
    """Same state in both codes, one evaluation each: compare the rates.

    PySPH: one ``compute_accelerations`` (its EOS, velocity gradient,
    artificial stress, continuity, momentum, viscosity, Hooke rate, XSPH).
    sphbench: one ``advance`` step of dt = 1e-13, so (new - old) / dt is the
    rate for rho and S (explicit update), for v up to O(dt) (its acceleration
    uses the stress after the update), and x gives the XSPH velocity."""
    from sphbench.catalogue import validate
    from sphbench.integrate import Simulation

    pa = app.particles[0]
    n = pa.get_number_of_particles()
    x, y = pa.x.copy(), pa.y.copy()
    k = 2.0 * np.pi / 0.013
    U, S0 = 20.0, 1e5
    fields = {
        "du": U * np.sin(k * x) * np.cos(k * y), "dv": 0.7 * U * np.cos(k * x) * np.sin(1.3 * k * y),
        "rho": 1.0 + 1e-3 * np.sin(k * (x + y)),
        "s00": S0 * np.cos(k * x), "s01": S0 * np.sin(k * y), "s11": -S0 * np.cos(1.7 * k * y),
        "s22": 0.3 * S0 * np.sin(k * x),
    }
    pa.u[:] = pa.u + fields["du"]
    pa.v[:] = pa.v + fields["dv"]
    pa.rho[:] = fields["rho"]
    for c in ("s00", "s01", "s11", "s22"):
        getattr(pa, c)[:] = fields[c]
    app.solver.integrator.compute_accelerations()

    dt = 1e-13
    spec = dict(spec, time={"dt": dt, "steps": 1})
    sim = Simulation(validate(spec, "peer_pysph --check"))
    st = sim.state
    dx = app.dx
    index = {kk: i for i, kk in enumerate(map(tuple, np.round(np.stack([x, y], 1) / dx).astype(np.int64).tolist()))}
    perm = np.array([index[kk] for kk in map(tuple, np.round(st.x / dx).astype(np.int64).tolist())])
    st.v[:, 0] = pa.u[perm]
    st.v[:, 1] = pa.v[perm]
    st.rho[:] = pa.rho[perm]
    for c, (a, b) in (("s00", (0, 0)), ("s01", (0, 1)), ("s11", (1, 1)), ("s22", (2, 2))):
        st.S[:, a, b] = fields[c][perm]
        st.S[:, b, a] = fields[c][perm]
    x0, v0, rho0, S_0 = st.x.copy(), st.v.copy(), st.rho.copy(), st.S.copy()
    sim.rebuild()
    done, sim.t, code, sim.amax = sim.advance(1, np.inf, np.zeros((1, len(sim.diag_cols))))
    v1 = st.v.copy()
    rows = [
        ("density rate", pa.arho[perm], (st.rho - rho0) / dt),
        ("acceleration x", pa.au[perm], (v1[:, 0] - v0[:, 0]) / dt),
        ("acceleration y", pa.av[perm], (v1[:, 1] - v0[:, 1]) / dt),
        ("XSPH velocity x", pa.ax[perm] - pa.u[perm], (st.x[:, 0] - x0[:, 0]) / dt - v1[:, 0]),
        ("XSPH velocity y", pa.ay[perm] - pa.v[perm], (st.x[:, 1] - x0[:, 1]) / dt - v1[:, 1]),
    ]
    for c, (a, b) in (("as00", (0, 0)), ("as01", (0, 1)), ("as11", (1, 1)), ("as22", (2, 2))):
        rows.append((f"stress rate {c[1:]}", getattr(pa, c)[perm], (st.S[:, a, b] - S_0[:, a, b]) / dt))
    print(f"check: {n} particles, smooth velocity, density and stress fields set in both codes")
    worst = 0.0
    for name, ref, got in rows:
        err = float(np.abs(got - ref).max() / max(np.abs(ref).max(), 1e-300))
        worst = max(worst, err)
        big = np.abs(ref) > 0.1 * np.abs(ref).max()
        ratio = float(np.median(got[big] / ref[big]))  # a wrong coefficient shows here
        print(f"  {name:18s} max |PySPH| {np.abs(ref).max():.4g}  max |sphbench - PySPH| / max |PySPH| "
              f"{err:.2e}  median sphbench/PySPH {ratio:.6f}")
    print(f"check_worst_relative_difference={worst:.2e}")
    return 0


def main():
    import numba

    from sphbench.catalogue import validate

    threads, steps, reps = ARGS.threads, ARGS.steps, ARGS.repeats
    numba.set_num_threads(threads)
    out = tempfile.mkdtemp(prefix="peer_pysph_")

    try:
        import pysph
    except ImportError:
        raise SystemExit("PySPH is not installed here: see benchmarks/README.md for the recipe") from None

    app, pysph_setup_s = pysph_setup(threads, ARGS.dt, out)
    n_p = app.particles[0].get_number_of_particles()
    spec, notes = sphbench_spec(app, steps, ARGS.dt, ARGS.nominal_alpha, ARGS.skin)
    if ARGS.check:
        return check(app, spec)
    case = validate(spec, "peer_pysph")
    t0 = time.perf_counter()
    sb = SphbenchRun(case)
    n_s = sb.sim.scene.n
    dmax = same_particles(app, sb.sim.scene)
    py = PySPHRun(app)

    print(f"PySPH {pysph.__version__} rings example: {n_p} particles, dt {py.dt:g}, EPEC integrator, "
          f"{'OpenMP, OMP_NUM_THREADS=%d' % threads if threads > 1 else 'serial'}; "
          f"setup incl. compile {pysph_setup_s:.1f} s")
    print(f"sphbench: {n_s} particles ({n_s - notes['rim_particles']} in its two rings + "
          f"{notes['rim_particles']} one-particle rim bodies; max position difference {dmax:.2g} m), dt {case.time.dt:g}, "
          f"numba {numba.__version__} on {numba.get_num_threads()} thread(s)")
    print("physics: cubic spline h = %g dx; continuity; Hooke + Jaumann; Monaghan viscosity alpha %.4g "
          "(PySPH %g with c = %.1f; sphbench c = %.1f) beta %g; XSPH eps %g; artificial stress n 4 eps %g; "
          "u0 = +-%.2f m/s" % (app.hdx, notes["alpha_sphbench"], notes["alpha_pysph"], notes["c_pysph_bulk"],
                               notes["c_sphbench_longitudinal"], notes["beta"], notes["xsph_eps"],
                               notes["art_stress_eps"], notes["u0"]))

    tc = time.perf_counter()
    sb.steps(1)  # compiles the generated step (or loads it from the cache)
    sb_compile = time.perf_counter() - tc
    print(f"sphbench setup {tc - t0:.1f} s, compile/load {sb_compile:.1f} s")
    sb.steps(ARGS.warmup)
    py.steps(ARGS.warmup)

    tp, ts = [], []
    for r in range(reps):  # alternate, so a change of load hits both
        tp.append(py.steps(steps))
        ts.append(sb.steps(steps))
        print(f"repeat {r + 1}/{reps}: PySPH {n_p * steps / tp[-1]:.4g}, sphbench {n_s * steps / ts[-1]:.4g} "
              f"particle-steps/s", flush=True)
    pysph_tp = n_p * steps / statistics.median(tp)
    sph_tp = n_s * steps / statistics.median(ts)
    ratio = sph_tp / pysph_tp
    print(f"threads={threads} steps={steps} repeats={reps} particles={n_p}")
    print(f"pysph_particle_steps_per_second={pysph_tp:.4g}")
    print(f"sphbench_particle_steps_per_second={sph_tp:.4g}")
    print(f"sphbench_rebuilds={sb.sim.rebuilds} pairs={sb.sim.pairs}")
    paired = statistics.median(n_s * a / (n_p * b) for a, b in zip(tp, ts))
    print(f"ratio_median_of_repeats={paired:.3g}  (each repeat's sphbench/PySPH, run back to back)")
    print(f"ratio_per_force_evaluation={ratio / 2.0:.3g}  (PySPH's EPEC step evaluates twice)")
    if ARGS.phases:
        from sphbench.bench import phase_split

        rate = sb.sim.rebuilds / max(1, ARGS.warmup + 1 + reps * steps)
        for k, v in phase_split(sb.sim, max(steps // 4, 10), rate, blocks=reps).items():
            print(f"sphbench_phase_ms_per_step.{k}={1e3 * v:.3f}")
    print(f"ratio={ratio:.3g}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
