#!/bin/bash
# keep_run_tables.sh RUN_DIR DEST: what `liggfoam compare` reads of a finished,
# post-processed run (inputs.json, summary.json, post/summary.json and the
# tables it draws), copied to DEST for a record; the legs a resume set aside
# keep their status and timings only (the wall time sums them).
set -euo pipefail
[ $# -eq 2 ] || { echo "usage: $0 RUN_DIR DEST" >&2; exit 2; }
src=$1 dst=$2
[ -f "$src/post/summary.json" ] || { echo "$src: not post-processed (no post/summary.json)" >&2; exit 2; }
grep -q '"status": "complete"' "$src/summary.json" || { echo "$src: not a complete run" >&2; exit 2; }
mkdir -p "$dst/post"
cp "$src/inputs.json" "$src/summary.json" "$dst/"
cp "$src/post/summary.json" "$src/post/gs.csv" "$src/post/radial_profile.csv" \
   "$src/post/velocity_histogram.csv" "$dst/post/"
for leg in "$src"/superseded-*/summary.json; do
    [ -f "$leg" ] || continue
    name=$(basename "$(dirname "$leg")")
    mkdir -p "$dst/$name"
    python3 -c 'import json, sys
s = json.load(open(sys.argv[1]))
print(json.dumps({k: s[k] for k in ("status", "timings_s") if k in s}, indent=1))' "$leg" > "$dst/$name/summary.json"
done
