"""The wire protocol between the two codes, Python peers speaking it, and the test vectors the C++ halves are checked against.
May import liggfoam.base and liggfoam.models."""
