#!/usr/bin/env bash
# Sets up a fresh Debian 12 machine, builds doe and runs the main job on the built-in default scene:
# `doe run` renders the walking_xyz scene (30 s, two skinned people, 640x480), runs the filter and the
# tracker for all five variants, prints the summary tables and writes out/demo/report.html.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release
cmake --build build -j"$(nproc)"
build/bin/doe run scenes/walking_xyz.yaml -o out/demo --force
