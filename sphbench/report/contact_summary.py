"""Contact reports, all runs: the series each report compares and the summaries its JSON holds."""
from __future__ import annotations

from .contact_analysis import public


def bounce_summary(name: str, res: dict) -> dict:
    """wall_bounce / penalty_bounce JSON: restitution per variant, or, where a variant is a
    penalty contact, the main contact variant's measures beside every variant's."""
    pub = {v: public(r) for v, r in res.items()}
    out = {"restitution": {v: r["restitution"] for v, r in res.items()}, "variants": pub}
    if name == "penalty_bounce" or any(r["mode"] == "contact" for r in res.values()):
        main = "penalty" if "penalty" in res else next((v for v, r in res.items() if r["mode"] == "contact"), None)
        if main is not None:
            out = {"restitution": res[main]["restitution"], "particles_left_behind": res[main]["particles_left_behind"],
                   "min_gap": res[main]["min_gap"], "variant": main,
                   "restitution_by_variant": {v: r["restitution"] for v, r in res.items()},
                   "particles_left_behind_by_variant": {v: r["particles_left_behind"] for v, r in res.items()},
                   "variants": pub}
    return out


def xsph_eps_summary(pts: list) -> dict:
    """The XSPH eps sweep of wall_bounce (runs analysed by analyse_bounce, in order of
    eps): restitution, closest approach, penetration and particle disorder against eps."""
    return {"xsph_eps": [r["xsph"] for r in pts],
            "restitution_vs_eps": [r["restitution"] for r in pts],
            "min_gap_vs_eps": [r["min_gap"] for r in pts],
            "penetration_vs_eps": [r["penetration"] for r in pts],
            "disorder_vs_eps": [r["disorder"] for r in pts],
            "particles_left_behind_vs_eps": [r["particles_left_behind"] for r in pts]}


def friction_series(name: str, res: dict) -> tuple[list, list, list]:
    """(Appendix-value contact runs, resolved-slide contact runs, kernel-only runs), each by mu
    (the runs with no surface interaction: no_interaction_runs)."""
    def series(pred):
        return sorted((r for r in res.values() if pred(r)), key=lambda r: r["mu"])

    if name == "rolling":
        short = series(lambda r: r["mode"] == "contact" and not r["variant"].startswith("long"))
        long = series(lambda r: r["mode"] == "contact" and r["variant"].startswith("long"))
    else:
        short = series(lambda r: r["mode"] == "contact" and r["variant"] != "long_slide")
        long = series(lambda r: r["mode"] == "contact" and r["variant"] == "long_slide")
    kern = [r for r in res.values() if r["mode"] == "kernel"]
    return short, long, kern


def no_interaction_runs(res: dict) -> list:
    """The runs whose slider and surface do not interact at all (mode none)."""
    return [r for r in res.values() if r["mode"] == "none"]


def below_surface(r: dict) -> bool:
    """At the last frame, the slider's highest particle lies below the surface's lowest."""
    x = r["_x"][-1]
    return bool(x[r["_s"], 1].max() < x[~r["_s"], 1].min())


def friction_summary(short: list, long: list, kern: list, res: dict, none: list = ()) -> dict:
    """friction / rolling JSON: lists over mu of both series, the kernel-only runs, the runs
    with no surface interaction (when there are any), every run."""
    def lists(ser):
        return {"mu": [r["mu"] for r in ser],
                "mean_velocity_normalised": [r["mean_velocity_normalised"] for r in ser],
                "deceleration_over_mu_g": [r["deceleration_over_mu_g"] for r in ser],
                "normal_force_over_Mg": [r["normal_force_over_Mg"] for r in ser],
                "deceleration_over_mu_N": [r["deceleration_over_mu_N"] for r in ser],
                "rolling_onset_ratio": [r["rolling_onset_ratio"] for r in ser],
                "rolling_onset_time": [r["rolling_onset_time"] for r in ser],
                "rolling_onset_time_reference": [r["rolling_onset_time_reference"] for r in ser],
                "sliding_steps": [r["sliding_steps"] for r in ser]}

    out = dict(lists(short))
    out["rolling_onset_ratio_reference"] = (long or short)[0]["rolling_onset_ratio_reference"] if (long or short) else None
    out["dt_median"] = short[0]["dt_median"] if short else None
    out["resolved_slide"] = lists(long)
    out["kernel_only"] = {r["variant"]: {"mean_velocity_normalised": r["mean_velocity_normalised"]} for r in kern}
    if none:
        out["no_interaction"] = {r["variant"]: {"mean_velocity_normalised": r["mean_velocity_normalised"],
                                                "below_surface": below_surface(r),
                                                "t_end": float(r["_t"][-1])} for r in none}
    out["runs"] = {k: public(r) for k, r in res.items()}
    return out


def sliding_series(runs: dict) -> tuple[list, list]:
    """(the base case's runs by mu, the runs that differ from it in other keys, by label and mu)."""
    main = sorted((r for r in runs.values() if r["label"] == ""), key=lambda r: r["mu"])
    alt = sorted((r for r in runs.values() if r["label"] != ""), key=lambda r: (r["label"], r["mu"]))
    return main, alt


def sliding_summary(main: list, alt: list) -> dict:
    """sliding_block JSON: lists over mu of the base case's runs, the alternatives in full."""
    return {
        "mu": [r["mu"] for r in main],
        "deceleration_over_mu_g": [r["deceleration_over_mu_g"] for r in main],
        "normal_force_over_Mg": [r["normal_force_over_Mg"] for r in main],
        "sliding_steps": [r["sliding_steps"] for r in main],
        "final_velocity_normalised": [r["final_velocity_normalised"] for r in main],
        "alternatives": [dict(public(r)) for r in alt],
    }
