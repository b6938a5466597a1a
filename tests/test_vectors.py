"""The committed test vectors in coupling/vectors are what the reference
kernels give now, bit for bit, and their files are self-consistent."""

from __future__ import annotations

import json

import numpy as np

from liggfoam.models import kernels as k
from liggfoam.coupling import vectors
from liggfoam.cli import main


def test_committed_vectors_reproduce_bit_for_bit():
    assert vectors.stale_vectors() == [], "run 'liggfoam vectors' and commit coupling/vectors"
    assert main(["vectors", "--check"]) == 0


def test_regeneration_into_a_new_folder_is_identical(tmp_path):
    """Frames byte for byte; numbers to vectors.RELATIVE_TOLERANCE (numpy's
    vectorised math rounds differently on different CPUs)."""
    for path in vectors.write_vectors(tmp_path):
        committed = vectors.VECTORS_DIR / path.relative_to(tmp_path)
        if path.suffix == ".json":
            assert vectors.same_values(json.loads(path.read_text()), json.loads(committed.read_text())), path.name
        else:
            assert path.read_bytes() == committed.read_bytes(), path.name


def test_the_comparison_sees_a_changed_number():
    committed = json.loads((vectors.VECTORS_DIR / "kernel.json").read_text())
    changed = json.loads(json.dumps(committed))
    changed["W"][5] *= 1 + 1e-11
    assert vectors.same_values(committed, committed) and not vectors.same_values(committed, changed)


def test_vectors_round_trip_as_doubles():
    paf = json.loads((vectors.VECTORS_DIR / "paf.json").read_text())
    riser = paf["grids"]["riser"]
    solid = k.paf_solid_fraction(riser["x"], riser["y"], riser["radius"],
                                 riser["x_edges"], riser["y_edges"])
    np.testing.assert_allclose(solid, np.array(riser["solid_fraction"]), rtol=0,
                               atol=vectors.RELATIVE_TOLERANCE * np.abs(solid).max())
    assert solid.shape == (10, 160)
