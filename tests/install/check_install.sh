#!/usr/bin/env bash
# Installs doe (the command, doe::core and doe::filter) from BUILD_DIR into a scratch prefix, runs the
# installed command and builds and runs a stand-alone consumer project against the libraries. usage: check_install.sh SOURCE_DIR BUILD_DIR [SANITIZE]
# SANITIZE: the build's DOE_SANITIZE list; instrumented libraries need the consumer built with it too.
set -euo pipefail
source_dir=$1 build_dir=$2 sanitize=${3:-}
flags=()
if [ -n "$sanitize" ]; then
  flags=(-DCMAKE_CXX_FLAGS="-fsanitize=$sanitize" -DCMAKE_EXE_LINKER_FLAGS="-fsanitize=$sanitize")
fi
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cmake --install "$build_dir" --prefix "$scratch/prefix" > /dev/null
"$scratch/prefix/bin/doe" --version > /dev/null
cmake -S "$source_dir/tests/install/consumer" -B "$scratch/build" -DCMAKE_PREFIX_PATH="$scratch/prefix" \
      -DCMAKE_BUILD_TYPE=Release "${flags[@]}" > /dev/null
cmake --build "$scratch/build" -j2 > /dev/null
"$scratch/build/consumer"
