#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds doe and runs the test suite through ctest.
# Extra arguments go to ctest (e.g. -L unit, or -L long for the full-length validation runs); with
# none, everything but the long validation runs (-LE long).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
if [ $# -eq 0 ]; then set -- -LE long; fi
ctest --test-dir build -j"$(nproc)" --output-on-failure "$@"
