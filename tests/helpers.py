"""Small scenes for tests."""
from sphbench.catalogue import validate


def block_case(nx=10, ny=10, velocity=None, physics=None, steps=10, spacing=1.0, extra=None, **kw):
    d = {
        "name": "block",
        "spacing": spacing,
        "bodies": [{"name": "b", "geometry": {"shape": {"kind": "rectangle", "origin": [0, 0], "size": [nx * spacing, ny * spacing]}},
                    **({"velocity": velocity} if velocity else {})}],
        "physics": physics if physics is not None else {},
        "time": {"steps": steps},
        "output": {"frames": 2},
    }
    d.update(kw)
    if extra:
        d.update(extra)
    return validate(d, "test")


def block_toml(name: str, size: float = 4.0, steps: int = 4, frames: int = 2, velocity=(0.01, 0.0),
               more: str = "") -> str:
    """A case file's text: one square block ``b`` of side ``size`` on the unit lattice, moving
    at ``velocity``, run for ``steps`` steps with ``frames`` frames; ``more`` is TOML put
    after it (tables such as ``[variants.a]``)."""
    return f"""name = "{name}"
dimension = 2
spacing = 1.0
[[bodies]]
name = "b"
velocity = [{velocity[0]}, {velocity[1]}]
[bodies.geometry.shape]
kind = "rectangle"
origin = [0.0, 0.0]
size = [{size}, {size}]
[time]
steps = {steps}
[output]
frames = {frames}
{more}"""


def tbc_coarse(mu: float = 0.0, t_end: float = 258.6, frames: int = 4) -> dict:
    """Overrides of the tbc case (catalogue/tbc.toml) for a coarse array: 3 x 3 columns of
    2 x 2 x 10 under a sphere cap R 5 over the middle column, 10x faster than the Appendix
    (0.01c), down 1.5 by t = 129.3 and back by 258.6; ``mu`` the columns' friction.
    tests/test_tbc.py runs it to the end, benchmarks/tbc_column_stiffness.py to t = 60."""
    return {
        "bodies": {
            "columns": {"geometry": {"shape": {"size": [2.0, 2.0, 10.0]}},
                        "array": {"count": [3, 3, 1], "mu": mu}},
            "indenter": {"geometry": {"lattice_offset": [0.52, 0.52, 0.5],
                                      "shape": {"centre": [3.02, 3.02, 14.5], "radius": 5.0},
                                      "subtract": [{"kind": "box", "origin": [-10.0, -10.0, 13.0],
                                                    "size": [30.0, 30.0, 10.0]}]}},
        },
        "conditions": {"0": {"velocity": [0.0, 0.0, -0.0116],
                             "schedule": [[0.0, 1.0], [129.3, 1.0], [129.3, -1.0], [258.6, -1.0]]}},
        "time": {"t_end": t_end},
        "output": {"frames": frames, "diagnostics_every": 1},
    }
