"""Benchmarks as ratios on one machine: the DEM step costs, the side-by-side suite, and OpenFOAM's DPMFoam as the peer.
May import liggfoam.base, .models, .coupling and .runs."""
