"""Running a case: launching both codes, checkpoints, resume and branch, the
run folder, its outputs as written and read back, logs, the series file.
May import liggfoam.base, .models, .coupling and .inputs."""
