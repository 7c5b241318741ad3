#!/usr/bin/env bash
# Installs the Debian 12 packages doe needs. Idempotent: packages already present are left alone.
# Runs as root, or through sudo otherwise. Usage: bash tools/setup.sh
set -euo pipefail

packages=(
  # toolchain
  build-essential cmake pkg-config git
  # core / tools
  libeigen3-dev libopencv-dev libopencv-contrib-dev nlohmann-json3-dev libcli11-dev libspdlog-dev
  libyaml-cpp-dev libtbb-dev libdeflate-dev libisal-dev
  # sim
  libembree-dev libosmesa6-dev libgl-dev libassimp-dev assimp-testmodels
  # slam
  libceres-dev
  # tests and benchmarks
  googletest libgtest-dev libgmock-dev libbenchmark-dev librapidcheck-dev
  # reference checks and reports (Debian's python3, not a pyenv one)
  python3 python3-numpy python3-matplotlib
  # the evo interop test's virtual environment (evo itself comes from PyPI when it is reachable)
  python3-venv
  # `doe sweep --engine slurm` and its tests: a one-node cluster (tools/slurm_local.sh)
  slurmctld slurmd slurm-client munge
)

if [ "$(id -u)" -eq 0 ]; then
  sudo_cmd=()
elif command -v sudo >/dev/null 2>&1; then
  sudo_cmd=(sudo)
else
  echo "setup.sh: need root or sudo to install packages" >&2
  exit 2
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ "${#missing[@]}" -eq 0 ]; then
  echo "setup.sh: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "setup.sh: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -q
"${sudo_cmd[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
echo "setup.sh: done"
