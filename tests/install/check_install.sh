#!/usr/bin/env bash
# Installs doe::core and doe::filter from BUILD_DIR into a scratch prefix and builds and runs a
# stand-alone consumer project against them. usage: check_install.sh SOURCE_DIR BUILD_DIR
set -euo pipefail
source_dir=$1 build_dir=$2
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" > /dev/null
cmake -S "$source_dir/tests/install/consumer" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
      -DCMAKE_BUILD_TYPE=Release > /dev/null
cmake --build "$scratch/build" -j2 > /dev/null
"$scratch/build/consumer"
