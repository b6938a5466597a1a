"""liggfoam: LIGGGHTS + OpenFOAM CFD-DEM of fine particles in micro fluidized beds.

Subpackages along the data flow of a run, each importing only those before it:
``base`` (paths, atomic writes, OpenFOAM files), ``models`` (the reference
kernels), ``coupling`` (the wire protocol, its Python peers, the test
vectors), ``runs`` (a case, its inputs, launching and resuming), ``analysis``
(post-processing, pictures, report, compare, verification), ``bench``,
``batch``; ``cli`` (the ``liggfoam`` command) on top.
"""

__version__ = "0.1.0"

# The documented entry points of the cross-checks, importable as before
# (``from liggfoam import kernels``) without loading numpy for every import.
_SHORTCUTS = {"kernels": "models", "protocol": "coupling", "peers": "coupling"}


def __getattr__(name: str):
    if name == "open_run":  # a run folder as pyvista, xarray and pandas objects
        from .analysis.run_data import open_run
        return open_run
    if name in _SHORTCUTS:
        import importlib
        return importlib.import_module(f".{_SHORTCUTS[name]}.{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
