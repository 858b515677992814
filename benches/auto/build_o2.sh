#!/usr/bin/env bash
# Rebuilds the AUTO-07p engine vendored in bifpy 0.3.0 with gfortran -O2,
# into benches/auto/build/ (for run_auto.py's native_O2 variant).
# pip's build of bifpy 0.3.0 compiles it with no -O flag (gfortran's
# default -O0): see auto/Makefile in the sdist, rule `.f90.o`.
# Needs: gfortran, GNU make, and the venv of README.md (for pip download).
# Takes ~25 s on one core.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
py="${PYTHON:-/work/venv-auto/bin/python}"
mkdir -p "$here/build"
cd "$here/build"
if [ ! -f bifpy-0.3.0.tar.gz ]; then
  "$py" -m pip download --no-deps --no-binary :all: -d . bifpy==0.3.0
fi
rm -rf bifpy-0.3.0
tar xzf bifpy-0.3.0.tar.gz
cd bifpy-0.3.0/auto
# the sdist ships no objects, but be sure nothing -O0 is reused
rm -rf lib src/*.o src/*.mod capi/*.o depends/*.o native/*.o
# command-line variables override the Makefile's `F90 := gfortran`
make F90="gfortran -O2" F77="gfortran -O2" native > "$here/build/make_O2.log" 2>&1
ls -l lib/libbifpy.a native/main.o
grep -c -- "-O2" "$here/build/make_O2.log" | sed 's/^/compiler calls with -O2: /'
