"""What every stage uses: where the toolkit's files and executables are, atomic file writes, reading OpenFOAM's files.
Imports nothing of the toolkit."""
