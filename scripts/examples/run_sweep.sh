#!/usr/bin/env bash
# Drive a sweep from the shell: run it (again after an interruption: complete
# runs are skipped), then print the rows whose mean G_s exceeds the
# correlation. Exit status: liggfoam's (0 all complete, 1 a run failed,
# 2 bad input).
#   scripts/examples/run_sweep.sh [SWEEP_FILE]
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
sweep="${1:-$here/sweep_u0_hamaker.toml}"
liggfoam="$here/../../.venv/bin/liggfoam"

"$liggfoam" batch --list "$sweep"          # what is done, what is left
status=0
"$liggfoam" batch "$sweep" || status=$?
table="$(dirname "$sweep")/$(sed -n 's/^out *= *"\(.*\)"/\1/p' "$sweep")/batch_summary.csv"
echo "runs above the G_s* correlation:"
awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) col[$i] = i; next }
         $col["G_s_mean"] != "" && $col["G_s_mean"] > $col["G_s_star"] { print "  " $1 ": G_s " $col["G_s_mean"] " > " $col["G_s_star"] }' "$table"
exit $status
