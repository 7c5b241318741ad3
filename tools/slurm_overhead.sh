#!/usr/bin/env bash
# The Slurm engine's overhead against the local engine on this machine: the same sweep once with
# `--workers N` and once as a job array on a one-node cluster of this machine's CPUs
# (tools/slurm_local.sh), each into a fresh folder; prints both wall times, the overhead, and whether the
# tables are identical; also the time from starting the cluster to a first task running.
#
#   bash tools/slurm_overhead.sh [MANIFEST] [FRAMES] [WORKERS]
#
# Defaults: scenes/sweeps/fr3.yaml with frames: 300 (the manifest is copied with its scene paths made
# absolute and `frames` set), 2 workers. Uses build/bin/doe; the work folder is /tmp/doe-slurm-overhead.
set -euo pipefail
cd "$(dirname "$0")/.."
manifest=${1:-scenes/sweeps/fr3.yaml}
frames=${2:-300}
workers=${3:-2}
work=/tmp/doe-slurm-overhead
doe=$PWD/build/bin/doe
[ -x "$doe" ] || { echo "slurm_overhead: build doe first (build/bin/doe)" >&2; exit 2; }
rm -rf "$work"
mkdir -p "$work"

# The manifest with absolute scene paths and the frame count.
dir=$(cd "$(dirname "$manifest")" && pwd)
python3 - "$manifest" "$dir" "$frames" >"$work/manifest.yaml" <<'EOF'
import os, sys
path, folder, frames = sys.argv[1], sys.argv[2], sys.argv[3]
for line in open(path):
    s = line.strip()
    if s.startswith("- ") and s.endswith(".yaml"):
        line = "  - " + os.path.normpath(os.path.join(folder, s[2:].strip())) + "\n"
    if s.startswith("frames:") or s.startswith("workers:"):
        continue
    sys.stdout.write(line)
print("frames: " + frames)
EOF

now() { date +%s.%N; }
echo "slurm_overhead: $manifest, frames $frames, $workers workers / CPUs" >&2
t0=$(now)
"$doe" sweep "$work/manifest.yaml" -o "$work/local" --workers "$workers" -q >/dev/null
t1=$(now)
local_s=$(echo "$t1 - $t0" | bc)
echo "slurm_overhead: local engine $local_s s" >&2

trap 'bash tools/slurm_local.sh down "$work/cluster" >/dev/null 2>&1 || true' EXIT
up_start=$(now)
eval "export $(bash tools/slurm_local.sh up "$work/cluster")"
up_s=$(echo "$(now) - $up_start" | bc)
# Cluster start to a first task running: one trivial task, polled every 50 ms.
first=$(sbatch --parsable --job-name=doe-first-task --output=/dev/null --wrap "sleep 2")
while [ -n "$(squeue -h -j "$first" -t PENDING -o %i 2>/dev/null)" ]; do sleep 0.05; done
first_s=$(echo "$(now) - $up_start" | bc)
while [ -n "$(squeue -h -j "$first" -o %i 2>/dev/null)" ]; do sleep 0.2; done
t2=$(now)
"$doe" sweep "$work/manifest.yaml" -o "$work/slurm" --engine slurm -q >/dev/null
t3=$(now)
slurm_s=$(echo "$t3 - $t2" | bc)
same=yes
for t in sweep.csv sweep.md sweep.json; do cmp -s "$work/local/$t" "$work/slurm/$t" || same=no; done
overhead=$(echo "scale=2; 100 * ($slurm_s - $local_s) / $local_s" | bc)
echo "local engine: ${local_s} s; slurm engine: ${slurm_s} s (cluster up in ${up_s} s, first task running ${first_s} s after the start; neither counted); overhead ${overhead} %; identical tables: $same"
