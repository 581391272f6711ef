"""sphbench: run, check and report SPH simulations of solids.

Python API (docs/ECOSYSTEM.md): ``sphbench.run(case, variant=..., overrides=...)`` runs a
case and returns its ``xarray.Dataset``; ``sphbench.open_run(path)`` opens a stored run;
``sphbench.export_vtk`` and ``sphbench.animate_run`` write ParaView files and animations.
"""
import os as _os

__version__ = "0.1.0"

# numba's OpenMP threading layer (GNU libgomp) spins a thread that waits at the end of a
# parallel region 300,000 times before it sleeps; with another process on the machine the
# spinning takes the time slice the other thread needs, and 2 threads ran plate_hole 10 to
# 20 times slower than 1 (benchmarks/README.md, under_load.py). A passive wait (the thread
# sleeps at once) kept 2 threads at least as fast as 1 under load in every measurement.
# Read by libgomp when numba first starts its threads, so set here; a user's
# OMP_WAIT_POLICY or GOMP_SPINCOUNT is kept.
if "GOMP_SPINCOUNT" not in _os.environ and "OMP_WAIT_POLICY" not in _os.environ:
    _os.environ["OMP_WAIT_POLICY"] = "passive"

__all__ = ["run", "open_run", "export_vtk", "animate_run", "SpecError", "__version__"]

_LAZY = {"run": "api", "open_run": "api", "export_vtk": "export", "animate_run": "animate", "SpecError": "catalogue"}


def __getattr__(name):  # imported on first use, so that `import sphbench` stays light
    if name in _LAZY:
        import importlib

        mod = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(mod, name)
    raise AttributeError(f"module 'sphbench' has no attribute {name!r}")
