#!/usr/bin/env bash
# The rolling disk of Section 2.2 side by side: our rolling-disk binary
# (indirect method, continuation in alpha) and CasADi + IPOPT (direct
# collocation, warm-started along the same alpha targets), one after the
# other on this machine. Writes benches/results/casadi_disk.json and
# benches/results/casadi_disk.md.
#
# Python: $CASADI_VENV (default benches/casadi/.venv, created on first use
# with casadi 3.8.2 and numpy from PyPI). Cargo builds into $CARGO_TARGET_DIR
# (default target/). REPEATS (default 3) timed runs of each side;
# ONE_THREAD=1 (default) adds one run of ours on one thread. ROLLING_DISK=PATH
# times that binary instead of building the working tree's (ROLLING_DISK_NOTE:
# where it was built from, for the report).
#
# Usage: benches/casadi/run.sh
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
cd "$root"
venv="${CASADI_VENV:-$here/.venv}"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet casadi==3.8.2 numpy
fi
target="${CARGO_TARGET_DIR:-$root/target}"
if [ -n "${ROLLING_DISK:-}" ]; then
    binary="$ROLLING_DISK"
    source_note="prebuilt binary $ROLLING_DISK${ROLLING_DISK_NOTE:+: $ROLLING_DISK_NOTE}"
else
    cargo build --release -p contbvp-examples --bin rolling-disk >&2
    binary="$target/release/rolling-disk"
    modified="$(git status --porcelain --untracked-files=no | awk '{print $2}' | paste -sd, -)"
    source_note="built from the working tree at $(git rev-parse --short HEAD)${modified:+, modified: $modified}"
fi
one_thread=()
if [ "${ONE_THREAD:-1}" = 1 ]; then
    one_thread=(--one-thread)
fi
exec "$venv/bin/python" "$here/report.py" \
    --binary "$binary" --source-note "$source_note" \
    --python "$venv/bin/python" \
    --repeats "${REPEATS:-3}" "${one_thread[@]}" \
    --work "$target/casadi-disk" \
    --results "$root/benches/results"
