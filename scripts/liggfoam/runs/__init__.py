"""One run: a case and its validation, the LIGGGHTS input and OpenFOAM case it makes, launching, checkpoints, resume, the run folder.
May import liggfoam.base, .models and .coupling."""
