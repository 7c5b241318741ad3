#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds doe and runs the main job: `doe eval` on the bundled
# example trajectory pair (a drifting estimate against its ground truth).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
build/bin/doe eval tests/data/example_groundtruth.txt tests/data/example_estimate.txt
