"""A run's inputs: the case (its key table, its checks, its case.toml), the
LIGGGHTS input and the OpenFOAM case it makes. May import liggfoam.base,
.models and .coupling."""
