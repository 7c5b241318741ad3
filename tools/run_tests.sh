#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds doe and runs the test suite through ctest.
# Extra arguments go to ctest (e.g. -L unit, or -LE long to leave out the long validation runs).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
ctest --test-dir build -j"$(nproc)" --output-on-failure "$@"
