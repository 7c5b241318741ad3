#!/usr/bin/env bash
# Builds doe with AddressSanitizer + UndefinedBehaviorSanitizer (the `asan` preset in
# CMakePresets.json, into build-asan/) and runs the test suite under them. Needs the packages
# tools/setup.sh installs (run that, or tools/run_tests.sh, first). Extra arguments go to ctest
# (e.g. -L unit); with none, everything but the long validation runs (the preset's -LE long).
# The sanitizer options and suppression files (tests/sanitizers/) come from the `asan` test preset.
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset asan
cmake --build --preset asan -j"$(nproc)"
ctest --preset asan -j"$(nproc)" "$@"
