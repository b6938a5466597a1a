"""liggfoam: LIGGGHTS + OpenFOAM CFD-DEM of fine particles in micro fluidized beds.

Modules by concern: ``paths`` (where the built executables and templates
live, and the environment they run in), ``foam_case`` (OpenFOAM case
generation from the template in ``cases/``), ``foam_io`` (reading OpenFOAM
fields and logs), ``cli`` (the ``liggfoam`` command).
"""

__version__ = "0.1.0"
