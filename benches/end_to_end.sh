#!/usr/bin/env bash
# End-to-end cost of the paper's reproductions: wall time, peak resident
# memory and the solver work behind each run (BVP solves, Newton
# iterations, Jacobian evaluations, factorizations, residual evaluations,
# as the binaries print them from bvp_core::work_totals).
#
# Runs, one after the other (the machine has 2 cores; run nothing beside
# it when the times are to be quoted):
#   disk-2.2      rolling-disk                        (Section 2.2)
#   ball-3.2      rolling-ball --scenario sigmoid     (Section 3.2)
#   ball-3.3      rolling-ball --scenario relu        (Section 3.3)
# Wall time and peak RSS come from GNU time (Debian package `time`).
#
# Usage: benches/end_to_end.sh [RUN ...]   (default: all three)
# Writes benches/results/end_to_end.md (the table) and one log per run in
# benches/results/end_to_end/; the runs write their outputs (figures,
# summary.json) under target/end_to_end/.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
if [ ! -x /usr/bin/time ]; then
    echo "end_to_end.sh: needs GNU time at /usr/bin/time (apt-get install time)" >&2
    exit 1
fi
runs=("$@")
if [ ${#runs[@]} -eq 0 ]; then
    runs=(disk-2.2 ball-3.2 ball-3.3)
fi
cargo build --release -p contbvp-examples >&2
results="$root/benches/results"
logs="$results/end_to_end"
mkdir -p "$logs"
table="$results/end_to_end.md"
{
    echo "Measured $(date -u +%Y-%m-%d) on $(nproc) cores, $(git rev-parse --short HEAD)."
    echo
    echo "| run | wall [s] | peak RSS [MB] | BVP solves | Newton iterations | Jacobians | factorizations | residuals |"
    echo "|---|---|---|---|---|---|---|---|"
} >"$table"
for run in "${runs[@]}"; do
    case "$run" in
        disk-2.2) cmd=(target/release/rolling-disk --quiet --out "$root/target/end_to_end/disk-2.2") ;;
        ball-3.2) cmd=(target/release/rolling-ball --scenario sigmoid --quiet --out "$root/target/end_to_end/ball-3.2") ;;
        ball-3.3) cmd=(target/release/rolling-ball --scenario relu --quiet --out "$root/target/end_to_end/ball-3.3") ;;
        *)
            echo "end_to_end.sh: unknown run $run (disk-2.2, ball-3.2, ball-3.3)" >&2
            exit 1
            ;;
    esac
    echo "end_to_end.sh: $run: ${cmd[*]}" >&2
    log="$logs/$run.log"
    /usr/bin/time -f "time: %e s %M KB" "${cmd[@]}" >"$log" 2>&1 || {
        echo "end_to_end.sh: $run failed, see $log" >&2
        exit 1
    }
    wall=$(sed -n 's/^time: \([0-9.]*\) s \([0-9]*\) KB$/\1/p' "$log")
    kb=$(sed -n 's/^time: \([0-9.]*\) s \([0-9]*\) KB$/\2/p' "$log")
    work=$(grep '^work: ' "$log" | tail -1)
    count() { echo "$work" | sed -n "s/.* \([0-9]*\) $1.*/\1/p"; }
    echo "| $run | $wall | $((kb / 1024)) | $(count 'BVP solves') | $(count 'Newton iterations') | $(count 'Jacobian evaluations') | $(count 'factorizations') | $(count 'residual evaluations') |" >>"$table"
done
cat "$table"
