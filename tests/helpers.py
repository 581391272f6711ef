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
