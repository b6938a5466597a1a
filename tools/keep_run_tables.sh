#!/bin/bash
# keep_run_tables.sh RUN_DIR DEST: what `liggfoam compare` reads of a finished,
# post-processed run, copied to DEST for a record (liggfoam.analysis.compare.keep_tables).
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 RUN_DIR DEST" >&2; exit 2; }
exec "$(dirname "$0")/../.venv/bin/python" -c '
import sys
from liggfoam.analysis.compare import keep_tables
try:
    keep_tables(sys.argv[1], sys.argv[2])
except (OSError, ValueError, RuntimeError) as error:  # CaseError is a ValueError
    sys.exit(print(error, file=sys.stderr) or 2)' "$1" "$2"
