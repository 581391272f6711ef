"""The record a physics term hands to the stack.

A term contributes code snippets to fixed insertion points of the generated
step (see :mod:`sphbench.stack` for the variables in scope at each point) plus
the scalar parameters and per-particle arrays it reads. Snippets are methods of
the dimension ``d`` so one term serves 2D and 3D.

Insertion points, in step order:
    pass1_init / pass1_pair / pass1_store    velocity gradient + density pass
    update                                   per particle, after the Jaumann/Hooke
                                             update of S and before sigma is formed
    update_sigma                             per particle, after sigma (and sr2) are set
    pass2_init / pass2_pair / pass2_store    acceleration pass; pass2_pair may add to
                                             the pair tensor t{a}{b} or to acc a{a}
                                             (with symmetric_pair_tensor set, only
                                             to t{a}{b} with a <= b)
    step                                     inside the time loop, after pass2, before
                                             integration (e.g. contact forces)
    accel                                    per particle acceleration additions in the
                                             integration loop (``ax{a}``)
"""
from __future__ import annotations

from dataclasses import dataclass, field


@dataclass
class Term:
    name: str
    values: dict[str, float] = field(default_factory=dict)  # scalar params -> P_<name>
    arrays: tuple[str, ...] = ()  # extra per-particle arrays passed through the step
    needs_w: bool = False  # the pair loops need the kernel value fw (W = wfac * fw)
    imports: str = ""
    stored: tuple[str, ...] = ()  # (n,) arrays of ``arrays`` written to every frame as (time, particle) variables
    # False when the term makes sr2 (hence the pass-2 pair tensor) non-symmetric
    keeps_sr2_symmetric: bool = True
    # set by the stack before it asks for snippets: the pair tensor is symmetric, so
    # pass2_pair need only add to t{a}{b} with a <= b (the stack mirrors the rest)
    symmetric_pair_tensor: bool = False
    # every pass-2 contribution of the term goes through the pair tensor t{a}{b}
    # (symmetric in i, j): then the pair's force on j is minus that on i, and the stack
    # may evaluate each pair once (split rows). False for a term that adds to a{a}.
    pair_antisymmetric = True  # a class attribute (not a field): a subclass may make it a property

    def pass1_init(self, d):
        return ""

    def pass1_pair(self, d):
        return ""

    def pass1_store(self, d):
        return ""

    def update(self, d):
        return ""

    def update_sigma(self, d):
        return ""

    def pass2_init(self, d):
        return ""

    def pass2_pair(self, d):
        return ""

    def pass2_store(self, d):
        return ""

    def step(self, d):
        return ""

    def accel(self, d):
        return ""

    def key(self) -> str:
        """What decides the generated code (not parameter values)."""
        return self.name

    def scene_arrays(self, scene) -> dict:
        """Initial values of this term's ``arrays`` that are not (n, d, d) zeros
        (any shape and dtype); called once by scene.build_scene."""
        return {}

    def rebuild(self, sim) -> None:
        """Called by Simulation.rebuild after the kernel neighbour list is rebuilt
        (``sim.nlist``): a term may rebuild lists of its own here and store them in
        ``sim.state.extra`` under names in its ``arrays`` (same dtype and rank each
        time, so the compiled step is reused)."""
        return None
