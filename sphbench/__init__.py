"""sphbench: run, check and report SPH simulations of solids.

Python API (docs/ECOSYSTEM.md): ``sphbench.run(case, variant=..., overrides=...)`` runs a
case and returns its ``xarray.Dataset``; ``sphbench.open_run(path)`` opens a stored run;
``sphbench.export_vtk`` and ``sphbench.animate_run`` write ParaView files and animations.
"""
__version__ = "0.1.0"

__all__ = ["run", "open_run", "export_vtk", "animate_run", "SpecError", "__version__"]

_LAZY = {"run": "api", "open_run": "api", "export_vtk": "export", "animate_run": "animate", "SpecError": "catalogue"}


def __getattr__(name):  # imported on first use, so that `import sphbench` stays light
    if name in _LAZY:
        import importlib

        mod = importlib.import_module(f".{_LAZY[name]}", __name__)
        return getattr(mod, name)
    raise AttributeError(f"module 'sphbench' has no attribute {name!r}")
