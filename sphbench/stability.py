"""The stability suite: deliberately hard cases, each run (or an existing
complete run of the same spec reused) and judged from measured quantities only.

A verdict never looks at a case's name: :func:`assess` reads a stored run (its
frames, per-step diagnostics, status and resolved spec) and returns

    stable     none of the checks below fired
    unstable   the run stopped (non-finite value or a speed above 10 c: integrate.py),
               or its mechanical energy rose more than ENERGY_GROWTH above where it
               started (energy made from nothing; only checked where nothing does
               work on the bodies: no prescribed motion, no body force)
    fractured  connectivity loss: pairs of particles of one body that were first or
               second lattice neighbours at t = 0 (closer than 1.5 dx) are further
               apart than the kernel support 2h at the last frame (they no longer
               interact: measures.fracture_history)
    drifted    conservation lost where it must hold (free bodies, no body force, no
               prescribed motion): total linear momentum drifted by more than
               LINEAR_DRIFT relative (per step), or, in 2D, the angular momentum by
               more than ANGULAR_DRIFT of its initial value

"unstable" outranks the others (the run's numbers are not usable at all); between
fractured and drifted the verdict is the trouble that began first (a spin that
loses its angular momentum to spurious stresses and then rearranges its particles
drifted first), and every trouble found is listed with its onset under ``flags``.
``step`` is the step at which the verdict's trouble began: the first step above the
energy or drift limit, the step the run stopped, or the step of the first frame
with a broken pair.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Callable

import numpy as np

from . import measures, store
from .catalogue import explicit_dict, resolve, resolve_raw
from .limits import ANGULAR_DRIFT, ENERGY_GROWTH, FRACTURE_PAIRS, LINEAR_DRIFT
from .runs import case_of
from .spec import Case


def isolated(case: Case) -> bool:
    """Nothing acts on the bodies from outside: every body free, no conditions, no
    body force (then momentum and energy must be conserved)."""
    if any(b.motion != "free" for b in case.bodies) or case.conditions:
        return False
    g = case.physics.body_force
    return not (g is not None and any(g))


def _step_of_time(ds, t):
    ts = ds.time_of_step.values
    k = int(np.searchsorted(ts, t - 1e-12))
    return min(k, len(ts) - 1) + 1  # diagnostics row k is step k + 1


def assess(ds) -> dict:
    """Verdict of one stored run (see the module doc) and the measures behind it."""
    case = case_of(ds)
    free = isolated(case)
    flags = []
    status = ds.attrs.get("status")
    steps = int(ds.attrs.get("steps", 0))
    m = ds.mass.values
    v0 = ds.velocity.values[0]
    ke0 = 0.5 * float(np.sum(m * np.sum(v0**2, axis=1)))
    E = ds.kinetic_energy.values + ds.strain_energy.values
    nE = len(E)
    measured = {"steps": steps, "status": status, "isolated": free}
    if status == "unstable":
        flags.append({"verdict": "unstable", "step": steps, "measure": ds.attrs.get("message", "")})
    if free and nE:
        e0 = ke0 if ke0 > 0 else float(E[0])
        growth = (E - e0) / e0 if e0 > 0 else np.zeros_like(E)
        bad = np.flatnonzero(~(growth <= ENERGY_GROWTH))
        measured["energy_growth_max"] = float(np.nanmax(growth)) if np.isfinite(growth).any() else None
        if len(bad):
            k = int(bad[0])
            gmax = np.nanmax(growth) if np.isfinite(growth).any() else math.inf
            flags.append({"verdict": "unstable", "step": k + 1,
                          "measure": f"energy rose {100 * ENERGY_GROWTH:.0f}% above its initial value at step {k + 1} "
                                     f"(largest: x{1 + gmax:.3g})"})
    # connectivity
    fh = measures.fracture_history(ds)
    broken = fh["broken"]
    measured["broken_pairs_end"] = int(broken[-1])
    measured["initial_pairs"] = fh["pairs"]
    if broken[-1] > FRACTURE_PAIRS:
        k = int(np.flatnonzero(broken > FRACTURE_PAIRS)[0])
        step = int(ds.frame_step.values[k])
        flags.append({"verdict": "fractured", "step": step,
                      "measure": f"{int(broken[-1])} of {fh['pairs']} initial neighbour pairs beyond 2h "
                                 f"({100 * broken[-1] / max(fh['pairs'], 1):.2g}%); first at t = {ds.time.values[k]:.4g}"})
    # conservation
    if free and nE:
        p = measures.step_momentum(ds)
        p0 = measures.body_momenta(ds)[0].sum(axis=0)
        # relative to |P0|; a body with no net momentum (a spin) relative to sum m |v|
        scale = float(np.linalg.norm(p0))
        mv = float(np.sum(m * np.linalg.norm(v0, axis=1)))
        if scale <= 1e-6 * mv:
            scale = mv
        if scale > 0:
            drift = np.linalg.norm(p - p0, axis=1) / scale
            measured["linear_drift_max"] = float(np.nanmax(drift))
            bad = np.flatnonzero(~(drift <= LINEAR_DRIFT))
            if len(bad):
                flags.append({"verdict": "drifted", "step": int(bad[0]) + 1,
                              "measure": f"linear momentum drift {np.nanmax(drift):.2e} relative (limit {LINEAR_DRIFT:g})"})
        if case.dimension == 2 and "angular_momentum_z" in ds:
            x0 = ds.position.values[0]
            L0 = float(np.sum(m * (x0[:, 0] * v0[:, 1] - x0[:, 1] * v0[:, 0])))
            Lscale = float(np.sum(m * np.linalg.norm(x0 - x0.mean(axis=0), axis=1) * np.linalg.norm(v0, axis=1)))
            if abs(L0) > 1e-3 * Lscale and Lscale > 0:
                L = ds.angular_momentum_z.values
                rel = np.abs(L - L0) / abs(L0)
                measured["angular_drift_max"] = float(np.nanmax(rel))
                bad = np.flatnonzero(~(rel <= ANGULAR_DRIFT))
                if len(bad):
                    k = int(bad[0])
                    flags.append({"verdict": "drifted", "step": k + 1,
                                  "measure": f"angular momentum {L[k] / L0:.3f} L0 at step {k + 1} "
                                             f"(end {L[-1] / L0:.3f} L0; limit +-{100 * ANGULAR_DRIFT:.0f}%)"})
    worst = [f for f in flags if f["verdict"] == "unstable"]
    if worst:
        pick = min(worst, key=lambda f: f["step"])
    elif flags:
        pick = min(flags, key=lambda f: f["step"])
    else:
        pick = {"verdict": "stable", "step": None, "measure": _stable_measure(measured)}
    return {"verdict": pick["verdict"], "measure": pick["measure"], "step": pick["step"], "flags": flags,
            "measures": measured}


def _stable_measure(m: dict) -> str:
    parts = []
    if m.get("energy_growth_max") is not None:
        parts.append(f"energy growth {100 * m['energy_growth_max']:.2g}%")
    if m.get("linear_drift_max") is not None:
        parts.append(f"momentum drift {m['linear_drift_max']:.1e}")
    if m.get("angular_drift_max") is not None:
        parts.append(f"L drift {100 * m['angular_drift_max']:.2g}%")
    parts.append(f"{m['broken_pairs_end']} broken pairs")
    if not m.get("isolated"):
        parts.append("energy and momentum not checked (fixed or driven bodies, body force)")
    return ", ".join(parts)


# ---------------------------------------------------------------- the suite
@dataclass
class SuiteCase:
    name: str
    what: str
    build: Callable[[], Case]


def _derived(base: Case, suite_name: str, overrides: dict) -> Case:
    """A catalogue case changed for the suite, stored as results/stability/<suite_name>-..."""
    raw = explicit_dict(base)  # its artificial stress's form as the base has it (pairs "all" written out)
    from .catalogue import merge

    raw = merge(raw, overrides, "")
    raw["name"] = "stability"
    raw["variant"] = suite_name
    return resolve_raw(raw, f"stability:{suite_name}")


def _dt_case() -> Case:
    base = resolve("angular_momentum", "elastic_xsph0_corrected")
    c = base.max_sound_speed() + abs(base.bodies[0].spin) * 12.0
    dt = 1.5 * base.h / c  # Courant 1.5 on h: 1.5 times the accepted limit spec.CFL_LIMIT = 1.0
    return _derived(base, "dt_above_limit", {"time": {"dt": dt, "allow_unstable_dt": True}})


def _light_ball(art: bool) -> Case:
    """A free ball of density 0.1 (A.3's lightest ball B) turning very slowly
    (omega 1e-4, corrected gradient): its only stress is a tiny centrifugal tension,
    nothing should happen. With the artificial stress on (eps 0.3, n 6) its energy
    grows exponentially; off, it stays put."""
    base = resolve("angular_momentum", "elastic_xsph0_corrected")
    ov = {"bodies": {"ball": {"spin": 1e-4, "particle_mass": 0.1, "material": {"rho": 0.1}}},
          "time": {"t_end": 4000.0}, "output": {"frames": 40}}
    if not art:
        ov["physics"] = {"artificial_stress": False}
    return _derived(base, "light_ball_" + ("artificial_stress" if art else "no_artificial_stress"), ov)


def _friction_case() -> Case:
    """A.7's ball sliding on a fixed surface at mu 1.2 (the top of the Appendix's range),
    in the friction case's `long_slide` variant, whose sliding phase spans
    many steps (the Appendix's own values stop the slide within a fraction of a step)."""
    try:
        return resolve("friction", "long_slide", {"interactions": {"0": {"mu": 1.2}}})
    except Exception as e:  # noqa: BLE001 - a catalogue of one's own may lack the friction case
        raise LookupError(f"needs the friction case of issue 3 ({e})") from None


def _total(variant: str, name: str) -> Case:
    """A.4's spinning ball in the total Lagrangian form (physics/total_lagrangian.py):
    no artificial stress, no separate gradient correction (both refused with it)."""
    base = resolve("angular_momentum", variant)
    return _derived(base, name, {"physics": {"formulation": "total", "artificial_stress": False,
                                             "gradient_correction": False}})


SUITE: list[SuiteCase] = [
    SuiteCase("slowest_impact", "A.3 at 0.0001c, M_A/M_B = 10, kernel contact (the thesis's rip-apart case, Fig 3.10)",
              lambda: resolve("linear_momentum", "u0.0001c")),
    SuiteCase("rings_uncorrected", "A.5 rubber rings at +-0.1 without artificial stress",
              lambda: resolve("rubber_rings", "stress_off")),
    SuiteCase("rings_corrected", "A.5 rubber rings at +-0.1 with artificial stress n 6, eps 0.4",
              lambda: resolve("rubber_rings", "stress_n6_eps04")),
    SuiteCase("rings_half_speed_uncorrected", "A.5 rings at +-0.05 without artificial stress",
              lambda: resolve("rubber_rings", "half_speed_stress_off")),
    SuiteCase("rings_half_speed_corrected", "A.5 rings at +-0.05 with artificial stress n 6",
              lambda: resolve("rubber_rings", "half_speed_stress_n6")),
    SuiteCase("dt_above_limit",
              "the elastic spinning ball (stable at Courant 0.3, measured stable up to 1.2) at a fixed dt of Courant 1.5",
              _dt_case),
    SuiteCase("large_spin", "A.4 as written: omega 0.1, rim speed ~c, XSPH off",
              lambda: resolve("angular_momentum", "appendix_xsph0")),
    SuiteCase("high_friction_slide", "A.7 ball sliding on a fixed surface at mu 1.2 (friction/long_slide: vx 0.1, g 0.001)",
              _friction_case),
    SuiteCase("spin_standard_gradient", "A.4 at omega 0.01, XSPH off, standard SPH velocity gradient",
              lambda: resolve("angular_momentum", "elastic_xsph0")),
    SuiteCase("spin_corrected_gradient", "A.4 at omega 0.01, XSPH off, kernel gradient correction",
              lambda: resolve("angular_momentum", "elastic_xsph0_corrected")),
    SuiteCase("light_ball_art_stress", "a free ball of density 0.1 turning at omega 1e-4, artificial stress eps 0.3 n 6",
              lambda: _light_ball(True)),
    SuiteCase("light_ball_no_art_stress", "the same ball without artificial stress",
              lambda: _light_ball(False)),
    SuiteCase("spin_total_lagrangian", "A.4 at omega 0.01, XSPH off, total Lagrangian form",
              lambda: _total("elastic_xsph0", "spin_total_lagrangian")),
    SuiteCase("large_spin_total_lagrangian", "A.4 as written (omega 0.1, rim speed ~c), total Lagrangian form",
              lambda: _total("appendix_xsph0", "large_spin_total_lagrangian")),
]


def run_one(case: Case, force: bool = False):
    """Run a case through the runner and return its stored dataset and what happened
    ("reused" or the run's message); unless ``force``, a stored run that counts for
    it (runs.reusable: complete, same spec, current engine) is taken instead. A run
    of an older engine is never judged as a fresh verdict: the case runs again."""
    from .runner import run_case

    res = run_case(case, force=force)
    return store.read(res.path), res.message


def run_suite(names: list[str] | None = None, force: bool = False, echo=None) -> list[dict]:
    rows = []
    for sc in SUITE:
        if names and sc.name not in names:
            continue
        try:
            case = sc.build()
        except LookupError as e:
            rows.append({"case": sc.name, "what": sc.what, "verdict": "not run", "measure": str(e), "step": None})
            continue
        if echo:
            echo(f"{sc.name}: running {case.name}/{case.variant or 'base'} ...")
        ds, msg = run_one(case, force)
        a = assess(ds)
        rows.append({"case": sc.name, "what": sc.what, "spec": f"{case.name}/{case.variant or 'base'}",
                     "verdict": a["verdict"], "measure": a["measure"], "step": a["step"], "flags": a["flags"],
                     "measures": a["measures"]})
    return rows


def format_table(rows: list[dict]) -> str:
    w = max([len(r["case"]) for r in rows] + [4])
    lines = [f"{'case':{w}s}  {'verdict':10s}  {'step':>7s}  measure", "-" * (w + 60)]
    for r in rows:
        step = "" if r["step"] is None else str(r["step"])
        lines.append(f"{r['case']:{w}s}  {r['verdict']:10s}  {step:>7s}  {r['measure']}")
    return "\n".join(lines)
