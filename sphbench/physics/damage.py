"""Continuum damage on tension only (thesis 5.3.2; docs/PHYSICS.md section 5).

A damage variable D in [0, 1] per particle weakens the tensile part of the
stress: the stress that the momentum equation sees is the undamaged (effective)
stress sigma = -P I + S with each tensile principal stress multiplied by 1 - D;
compressive principal stresses are carried in full. The deviatoric stress S and
the pressure P that the step integrates stay the undamaged ones, so the strain
follows from them by Hooke's law:

    eps = S / (2 G) - P / (3 K) I      (plane strain: eps_zz from S_zz, ~0)

and the damage models are driven by its largest principal value eps_max.

Two models, chosen by ``physics.damage.kind``:

``linear_softening`` (5.4, after Peerlings 1999): history kappa = max over time
of eps_max, and

    D = 0                                           kappa <  kappa0
    D = kappa_c (kappa - kappa0) / (kappa (kappa_c - kappa0))   kappa0 <= kappa < kappa_c
    D = 1                                           kappa >= kappa_c

so in uniaxial tension the stress falls linearly from E kappa0 at kappa0 to 0 at
kappa_c. D is a function of the monotone kappa, hence never decreases.

``grady_kipp`` (A.12, Grady & Kipp 1980 after Benz & Asphaug 1995): Weibull
flaws, n(eps) = k eps^m flaws per unit volume with activation strain below eps.
Flaw j = 1, 2, ... of the body (volume V, in the units of k) gets the threshold
eps_j = (j / (k V))^(1/m) and a particle drawn at random (numpy generator seeded
by ``seed``); drawing goes on until at least ``flaws_per_particle`` x N flaws are
placed (default ln N, Benz & Asphaug) and every particle holds one. While n_act
of a particle's n_tot flaws have thresholds below its current eps_max,

    d D^(1/3) / dt = c_g / R_s,   D^(1/3) <= (n_act / n_tot)^(1/3)

with c_g = growth_speed x (longitudinal sound speed) and R_s = growth_radius
(default h). D never decreases.

Damage-rate limit (``max_rate``, optional for both models; thesis 5.3.2 suggests a
damage evolution rate so that short strain fluctuations, such as the waves SPH
carries, cause less damage): dD/dt <= max_rate. With it, linear softening drives D
towards the law at the present strain, not at its history kappa,

    D <- max(D, min(D(eps_max), D + dt max_rate))

so a strain above kappa0 held for a time t adds at most max_rate t, and a strain
that has fallen adds nothing (a very large max_rate gives back the law of kappa);
Grady-Kipp caps each step's D at D + dt max_rate after the crack growth.

With ``gradient_correction = "momentum"`` the pair stress sr2 is (sigma / rho^2) B;
that term multiplies by B before this one runs, so a damaged particle's sr2 is
rebuilt here with B.

Per-particle arrays (pre-filled by :meth:`scene_arrays`): damage, kappa and,
for linear softening, kappa0 and kappa_c (+inf on bodies that do not damage); for
Grady-Kipp flaw_eps (N x max flaws, sorted, +inf padded), flaw_n and gk_rate
(c_g / R_s; 0 on bodies that do not damage). ``damage`` and ``kappa`` are stored in
every frame.

Caveat: the strain-energy diagnostic of the step is computed from the undamaged
S and P, so it over-reads the energy of damaged particles.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .base import Term


# ---------------------------------------------------------------- generated source
def strain_src(d: int) -> str:
    """Largest principal strain dm_e from the undamaged n{a}{b}, p (Hooke)."""
    if d == 2:
        return """dm_ip = p / (3.0 * K[i])
dm_ig = 0.5 / Gi
dm_exx = n00 * dm_ig - dm_ip
dm_eyy = n11 * dm_ig - dm_ip
dm_exy = n01 * dm_ig
dm_ezz = n22 * dm_ig - dm_ip
dm_e = 0.5 * (dm_exx + dm_eyy) + math.sqrt(0.25 * (dm_exx - dm_eyy) * (dm_exx - dm_eyy) + dm_exy * dm_exy)
if dm_ezz > dm_e:
    dm_e = dm_ezz"""
    return """dm_ip = p / (3.0 * K[i])
dm_ig = 0.5 / Gi
dm_em = np.empty((3, 3))
dm_em[0, 0] = n00 * dm_ig - dm_ip; dm_em[0, 1] = n01 * dm_ig; dm_em[0, 2] = n02 * dm_ig
dm_em[1, 0] = n01 * dm_ig; dm_em[1, 1] = n11 * dm_ig - dm_ip; dm_em[1, 2] = n12 * dm_ig
dm_em[2, 0] = n02 * dm_ig; dm_em[2, 1] = n12 * dm_ig; dm_em[2, 2] = n22 * dm_ig - dm_ip
dm_e = np.linalg.eigvalsh(dm_em)[2]"""


def _sr2_src(d: int, corrected: bool, indent: str = "    ") -> str:
    """Write sr2[i] from the softened locals s{a}{b}: sigma / rho^2, or with the
    momentum-form gradient correction (sigma / rho^2) B_i, the pair stress that
    physics/gradient_correction.py builds (its update_sigma runs before this term's,
    so the term rebuilds the product here)."""
    s = lambda a, b: f"s{min(a, b)}{max(a, b)}"  # noqa: E731
    if not corrected:
        return "\n".join(f"{indent}sr2[i, {a}, {b}] = {s(a, b)} * irho2" for a in range(d) for b in range(d))
    return "\n".join(f"{indent}sr2[i, {a}, {b}] = (" + " + ".join(f"{s(a, k)} * Bc[i, {k}, {b}]" for k in range(d))
                     + ") * irho2" for a in range(d) for b in range(d))


def apply_src(d: int, corrected: bool = False) -> str:
    """Scale the tensile principal parts of the local total stress s{a}{b} by
    1 - dm_d and write sig / sr2 (and the locals, for the terms after this one);
    ``corrected``: sr2 carries the momentum-form correction B (see _sr2_src)."""
    if d == 2:
        if corrected:
            return _APPLY_2D.split("    sr2[i, 0, 0]")[0] + _sr2_src(2, True)
        return _APPLY_2D
    back = "\n".join(f"    s{a}{b} = dm_sm[{a}, {b}]" for a in range(3) for b in range(3) if a <= b)
    store = "\n".join(f"    sig[i, {a}, {b}] = s{min(a, b)}{max(a, b)}" for a in range(3) for b in range(3))
    return _APPLY_3D.format(back=back, store=store + "\n" + _sr2_src(3, corrected))


_APPLY_2D = """if dm_d > 0.0:
    dm_th = 0.5 * math.atan2(2.0 * s01, s00 - s11)
    dm_c = math.cos(dm_th)
    dm_s = math.sin(dm_th)
    dm_p1 = dm_c * dm_c * s00 + 2.0 * dm_c * dm_s * s01 + dm_s * dm_s * s11
    dm_p2 = dm_s * dm_s * s00 - 2.0 * dm_c * dm_s * s01 + dm_c * dm_c * s11
    if dm_p1 > 0.0:
        dm_p1 *= 1.0 - dm_d
    if dm_p2 > 0.0:
        dm_p2 *= 1.0 - dm_d
    s00 = dm_c * dm_c * dm_p1 + dm_s * dm_s * dm_p2
    s11 = dm_s * dm_s * dm_p1 + dm_c * dm_c * dm_p2
    s01 = dm_c * dm_s * (dm_p1 - dm_p2)
    sig[i, 0, 0] = s00
    sig[i, 0, 1] = s01
    sig[i, 1, 0] = s01
    sig[i, 1, 1] = s11
    sr2[i, 0, 0] = s00 * irho2
    sr2[i, 0, 1] = s01 * irho2
    sr2[i, 1, 0] = s01 * irho2
    sr2[i, 1, 1] = s11 * irho2"""

_APPLY_3D = """if dm_d > 0.0:
    dm_sm = np.empty((3, 3))
    dm_sm[0, 0] = s00; dm_sm[0, 1] = s01; dm_sm[0, 2] = s02
    dm_sm[1, 0] = s01; dm_sm[1, 1] = s11; dm_sm[1, 2] = s12
    dm_sm[2, 0] = s02; dm_sm[2, 1] = s12; dm_sm[2, 2] = s22
    dm_ev, dm_vec = np.linalg.eigh(dm_sm)
    for dm_k in range(3):
        if dm_ev[dm_k] > 0.0:
            dm_ev[dm_k] *= 1.0 - dm_d
    for dm_a in range(3):
        for dm_b in range(3):
            dm_acc = 0.0
            for dm_k in range(3):
                dm_acc += dm_vec[dm_a, dm_k] * dm_ev[dm_k] * dm_vec[dm_b, dm_k]
            dm_sm[dm_a, dm_b] = dm_acc
{back}
{store}"""


# the linear-softening law in the generated source: dm_k the strain it is read at (the
# history maximum kappa, or with max_rate the present strain), {cap} the rate limit's line
_LINEAR_SRC = """{strain}
{kappa}
dm_k0 = kappa0[i]
dm_kc = kappa_c[i]
if dm_k >= dm_kc:
    dm_d = 1.0
elif dm_k >= dm_k0:
    dm_d = dm_kc * (dm_k - dm_k0) / (dm_k * (dm_kc - dm_k0))
else:
    dm_d = 0.0
{cap}if dm_d > damage[i]:
    damage[i] = dm_d
dm_d = damage[i]
{apply}"""
_KAPPA_HISTORY = """dm_k = kappa[i]
if dm_e > dm_k:
    dm_k = dm_e
    kappa[i] = dm_k"""
_KAPPA_RATE = """if dm_e > kappa[i]:
    kappa[i] = dm_e
dm_k = dm_e"""
_CAP_RATE = "dm_d = min(dm_d, damage[i] + dt * P_max_rate)\n"


@dataclass
class LinearSoftening(Term):
    kappa0: float = 0.0
    kappa_c: float = 1.0
    bodies: list | None = None
    max_rate: float | None = None  # P_max_rate in values when set
    corrected: bool = False  # sr2 carries the momentum-form gradient correction

    def update_sigma(self, ctx):
        d = ctx.dim
        if self.max_rate is not None:
            # D follows the law at the present strain, rising by at most dt * max_rate a
            # step; kappa keeps the history maximum (stored, not read by the law)
            return _LINEAR_SRC.format(strain=strain_src(d), kappa=_KAPPA_RATE, cap=_CAP_RATE,
                                      apply=apply_src(d, self.corrected))
        return _LINEAR_SRC.format(strain=strain_src(d), kappa=_KAPPA_HISTORY, cap="",
                                  apply=apply_src(d, self.corrected))

    def scene_arrays(self, scene) -> dict:
        n = scene.n
        k0 = np.full(n, np.inf)
        kc = np.full(n, np.inf)
        for k in _body_ids(scene, self.bodies):
            k0[scene.body == k] = self.kappa0
            kc[scene.body == k] = self.kappa_c
        return {"damage": np.zeros(n), "kappa": np.zeros(n), "kappa0": k0, "kappa_c": kc}


@dataclass
class GradyKipp(Term):
    m: float = 8.5
    k: float = 1.0
    length_unit: float = 1.0
    thickness: float = 1.0
    flaws_per_particle: float | None = None
    growth_speed: float = 0.4
    growth_radius: float | None = None
    seed: int = 0
    bodies: list | None = None
    max_rate: float | None = None  # P_max_rate in values when set
    corrected: bool = False  # sr2 carries the momentum-form gradient correction

    def update_sigma(self, ctx):
        d = ctx.dim
        store = "damage[i] = min(dm_rn * dm_rn * dm_rn, 1.0)"
        if self.max_rate is not None:
            store = "damage[i] = min(dm_rn * dm_rn * dm_rn, 1.0, damage[i] + dt * P_max_rate)"
        return f"""{strain_src(d)}
if dm_e > kappa[i]:
    kappa[i] = dm_e
dm_nf = flaw_n[i]
dm_na = 0
while dm_na < dm_nf and flaw_eps[i, dm_na] <= dm_e:
    dm_na += 1
if dm_na > 0:
    dm_r = damage[i] ** (1.0 / 3.0)
    dm_cap = (dm_na / dm_nf) ** (1.0 / 3.0)
    dm_rn = min(dm_r + dt * gk_rate[i], dm_cap)
    if dm_rn > dm_r:
        {store}
dm_d = damage[i]
{apply_src(d, self.corrected)}"""

    def scene_arrays(self, scene) -> dict:
        n = scene.n
        case = scene.case
        pick = np.zeros(n, bool)
        for k in _body_ids(scene, self.bodies):
            pick |= scene.body == k
        idx = np.flatnonzero(pick)
        vol_case = float(np.sum(scene.m[idx] / scene.rho0[idx]))  # case length units ^ dim
        if scene.dim == 2:
            vol_case *= self.thickness
        volume = vol_case * self.length_unit**3
        fpp = self.flaws_per_particle if self.flaws_per_particle is not None else math.log(max(len(idx), 2))
        eps, counts = seed_flaws(len(idx), volume, self.k, self.m, fpp, self.seed)
        flaw_eps = np.full((n, eps.shape[1]), np.inf)
        flaw_eps[idx] = eps
        flaw_n = np.zeros(n, np.int64)
        flaw_n[idx] = counts
        rs = self.growth_radius if self.growth_radius is not None else case.h
        rate = np.zeros(n)
        rate[idx] = self.growth_speed * scene.cs[idx] / rs
        return {"damage": np.zeros(n), "kappa": np.zeros(n), "flaw_eps": flaw_eps, "flaw_n": flaw_n,
                "gk_rate": rate}


def _body_ids(scene, bodies):
    return [k for k, nm in enumerate(scene.body_names) if bodies is None or nm in bodies]


# ---------------------------------------------------------------- plain numpy pieces
def seed_flaws(n: int, volume: float, k: float, m: float, flaws_per_particle: float, seed: int):
    """Weibull flaw thresholds for n particles of total volume ``volume`` (in the
    units of k), after Benz & Asphaug (1995): flaw j (1-based) has threshold
    (j / (k volume))^(1/m) and a uniformly random particle; at least
    round(flaws_per_particle * n) flaws are drawn, and drawing goes on until every
    particle holds one. Returns (thresholds (n, max count) sorted ascending and
    +inf padded, counts (n,)). Reproducible for a seed."""
    if n == 0:
        return np.full((0, 1), np.inf), np.zeros(0, np.int64)
    rng = np.random.default_rng(seed)
    total = max(1, int(round(flaws_per_particle * n)))
    owner = rng.integers(0, n, total)
    while len(np.unique(owner)) < n:
        owner = np.concatenate([owner, rng.integers(0, n, n)])
    # cut the extra draws at the one that covered the last empty particle
    _, first = np.unique(owner, return_index=True)
    owner = owner[: max(total, int(first.max()) + 1)]
    j = np.arange(1, len(owner) + 1, dtype=float)
    thr = (j / (k * volume)) ** (1.0 / m)
    counts = np.bincount(owner, minlength=n).astype(np.int64)
    out = np.full((n, int(counts.max())), np.inf)
    order = np.argsort(owner, kind="stable")  # j ascending within each particle
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    o = owner[order]
    slot = np.arange(len(owner)) - start[o]
    out[o, slot] = thr[order]
    return out, counts


def linear_softening(kappa, kappa0: float, kappa_c: float):
    """D(kappa) of the linear-softening law (array in, array out)."""
    kap = np.asarray(kappa, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        mid = kappa_c * (kap - kappa0) / (kap * (kappa_c - kappa0))
    return np.where(kap >= kappa_c, 1.0, np.where(kap >= kappa0, mid, 0.0))


def build(case):
    dm = case.physics.damage
    if dm is None:
        return None
    bodies = None if dm.bodies is None else list(dm.bodies)
    values = {} if dm.max_rate is None else {"max_rate": dm.max_rate}
    # the momentum-form correction multiplies sr2 by B before this term runs: the
    # softened sr2 is rebuilt with B (apply_src)
    corrected = case.physics.gradient_correction == "momentum"
    if dm.kind == "linear_softening":
        return LinearSoftening("damage_linear", values, arrays=("damage", "kappa", "kappa0", "kappa_c"),
                               stored=("damage", "kappa"), kappa0=dm.kappa0, kappa_c=dm.kappa_c, bodies=bodies,
                               max_rate=dm.max_rate, corrected=corrected)
    return GradyKipp("damage_grady_kipp", values, arrays=("damage", "kappa", "flaw_eps", "flaw_n", "gk_rate"),
                     stored=("damage", "kappa"), m=dm.m, k=dm.k, length_unit=dm.length_unit,
                     thickness=dm.thickness, flaws_per_particle=dm.flaws_per_particle,
                     growth_speed=dm.growth_speed, growth_radius=dm.growth_radius, seed=dm.seed, bodies=bodies,
                     max_rate=dm.max_rate, corrected=corrected)
