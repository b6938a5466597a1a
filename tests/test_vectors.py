"""The committed test vectors in coupling/vectors are what the reference
kernels give now, bit for bit, and their files are self-consistent."""

from __future__ import annotations

import json

import numpy as np

from liggfoam import kernels as k
from liggfoam import vectors
from liggfoam.cli import main


def test_committed_vectors_reproduce_bit_for_bit():
    assert vectors.stale_vectors() == [], "run 'liggfoam vectors' and commit coupling/vectors"
    assert main(["vectors", "--check"]) == 0


def test_regeneration_into_a_new_folder_is_identical(tmp_path):
    for path in vectors.write_vectors(tmp_path):
        committed = vectors.VECTORS_DIR / path.relative_to(tmp_path)
        assert path.read_bytes() == committed.read_bytes(), path.name


def test_vectors_round_trip_as_doubles():
    paf = json.loads((vectors.VECTORS_DIR / "paf.json").read_text())
    riser = paf["grids"]["riser"]
    solid = k.paf_solid_fraction(riser["x"], riser["y"], riser["radius"],
                                 riser["x_edges"], riser["y_edges"])
    assert np.array_equal(solid, np.array(riser["solid_fraction"]))
    assert solid.shape == (10, 160)
