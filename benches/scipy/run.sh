#!/usr/bin/env bash
# Solves the standard set with scipy.integrate.solve_bvp and writes
# benches/results/scipy_standard_set.json (read by the compare driver).
#
# Creates its own virtual environment benches/scipy/.venv on first use
# (numpy, scipy and threadpoolctl from PyPI). OPENBLAS_CORETYPE and
# OPENBLAS_L2_SIZE are unset for this command only, so that OpenBLAS picks
# its kernel for the real CPU; the kernel in use is recorded in the JSON
# (threadpoolctl) and printed.
#
# Usage: benches/scipy/run.sh [OUT_JSON]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
if [ ! -x "$venv/bin/python" ]; then
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet --upgrade pip
    "$venv/bin/pip" install --quiet numpy scipy threadpoolctl
fi
exec env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE "$venv/bin/python" "$here/standard_set.py" "$@"
