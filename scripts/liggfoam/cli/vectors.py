"""liggfoam vectors: the shared test vectors."""

from __future__ import annotations

import argparse
from pathlib import Path

from ..coupling import vectors


def add(sub) -> None:
    parser = sub.add_parser(
        "vectors", help="write (or --check) the shared test vectors in coupling/vectors",
        description="Reference inputs and outputs of every physics.md kernel, from liggfoam.models.kernels, "
                    "for C++ tests and in-house kernels. Reproducible bit for bit.")
    parser.add_argument("--out", default=str(vectors.VECTORS_DIR), help="folder to write to")
    parser.add_argument("--check", action="store_true",
                        help="write nothing; exit 1 if a committed file differs from a fresh render")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    if args.check:
        stale = vectors.stale_vectors(Path(args.out))
        for name in stale:
            print(f"{Path(args.out) / name}: differs from a fresh render")
        print("vectors up to date" if not stale else f"{len(stale)} vector file(s) stale")
        return 1 if stale else 0
    for path in vectors.write_vectors(Path(args.out)):
        print(f"wrote {path}")
    return 0
