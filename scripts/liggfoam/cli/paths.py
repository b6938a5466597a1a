"""liggfoam paths: where the toolkit's executables and templates are."""

from __future__ import annotations

import argparse

from ..base import paths


def add(sub) -> None:
    parser = sub.add_parser("paths", help="print where the toolkit's executables and templates are")
    parser.set_defaults(handler=handle)


def handle(args: argparse.Namespace) -> int:
    print(f"root            {paths.ROOT}\n"
          f"liggghts-pcdd   {paths.BUILD_BIN / 'liggghts-pcdd'}\n"
          f"pcddFoam        {paths.BUILD_BIN / 'pcddFoam'}\n"
          f"case template   {paths.TEMPLATE_OPENFOAM}\n"
          f"WM_PROJECT_DIR  {paths.OPENFOAM_PROJECT_DIR}")
    return 0
