#!/usr/bin/env bash
# Builds the libFuzzer targets (the `fuzz` preset: clang, ASan + UBSan, build-fuzz/) and runs each for a
# bounded number of executions, then prints per target the executions done, exec/s, corpus size,
# coverage and the result.
#
#   bash tools/fuzz.sh                         # every target, 1,000,000 executions each
#   bash tools/fuzz.sh scene trajectory        # only these targets
#   bash tools/fuzz.sh tum_list -runs=100000   # any libFuzzer flag, e.g. -max_total_time=60
#   FUZZ_JOBS=2 bash tools/fuzz.sh             # two targets at a time
#
# Targets: trajectory tum_list camera_yaml detections boxes instances scene sweep_manifest png.
# Each target's working corpus grows in build-fuzz/corpus/<target>/ (seeded from tests/fuzz/seeds/,
# tests/fuzz/regressions/ and repository files); crashing inputs land in build-fuzz/artifacts/<target>/
# and logs in build-fuzz/logs/<target>.log. A crash is a finding: fix the reader, minimise the input
# (build-fuzz/bin/<target>_fuzzer -minimize_crash=1 -runs=10000 CRASH) and add it to
# tests/fuzz/regressions/<target>/, where ctest replays it in every normal build.
# Exit status: 0 when no target found anything, 1 otherwise.
set -euo pipefail

root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
all_targets=(trajectory tum_list camera_yaml detections boxes instances scene sweep_manifest png)

targets=()
flags=()
for arg in "$@"; do
  case "$arg" in
    -h|--help) sed -n '2,17p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    -*) flags+=("$arg") ;;
    *) targets+=("$arg") ;;
  esac
done
[ ${#targets[@]} -gt 0 ] || targets=("${all_targets[@]}")
for t in "${targets[@]}"; do
  [[ " ${all_targets[*]} " == *" $t "* ]] || { echo "fuzz.sh: unknown target '$t' (targets: ${all_targets[*]})" >&2; exit 2; }
done
bound=(-runs=1000000)
for f in "${flags[@]+"${flags[@]}"}"; do
  case "$f" in -runs=*|-max_total_time=*) bound=() ;; esac
done

[ -f build-fuzz/CMakeCache.txt ] || cmake --preset fuzz
cmake --build --preset fuzz

dict_of() {
  case "$1" in
    trajectory|tum_list) echo tests/fuzz/dicts/tum.dict ;;
    camera_yaml) echo tests/fuzz/dicts/camera_yaml.dict ;;
    detections|boxes|instances) echo tests/fuzz/dicts/json.dict ;;
    scene) echo tests/fuzz/dicts/scene.dict ;;
    sweep_manifest) echo tests/fuzz/dicts/sweep_manifest.dict ;;
    png) echo tests/fuzz/dicts/png.dict ;;
  esac
}

# Repository files that are good seeds besides tests/fuzz/seeds/ (read-only corpus folders).
extra_corpus() {
  case "$1" in
    trajectory) echo tests/data ;;
    scene) echo scenes ;;
    sweep_manifest) echo scenes/sweeps ;;
  esac
}

run_one() {
  local t=$1
  local corpus=build-fuzz/corpus/$t artifacts=build-fuzz/artifacts/$t log=build-fuzz/logs/$t.log
  mkdir -p "$corpus" "$artifacts" build-fuzz/logs
  local inputs=("$corpus" "tests/fuzz/seeds/$t")
  [ -d "tests/fuzz/regressions/$t" ] && inputs+=("tests/fuzz/regressions/$t")
  local extra
  extra=$(extra_corpus "$t")
  [ -n "$extra" ] && inputs+=("$extra")
  local start=$SECONDS status=0
  "build-fuzz/bin/${t}_fuzzer" "${inputs[@]}" -dict="$(dict_of "$t")" -timeout=10 -rss_limit_mb=2048 \
    -max_len=8192 -print_final_stats=1 -artifact_prefix="$artifacts/" "${bound[@]+"${bound[@]}"}" \
    "${flags[@]+"${flags[@]}"}" >"$log" 2>&1 || status=$?
  echo "$t $status $((SECONDS - start))" >"build-fuzz/logs/$t.status"
}

running=0
for t in "${targets[@]}"; do
  echo "fuzz.sh: running $t (log build-fuzz/logs/$t.log)"
  run_one "$t" &
  running=$((running + 1))
  if [ "$running" -ge "${FUZZ_JOBS:-1}" ]; then wait -n || true; running=$((running - 1)); fi
done
wait

failed=0
printf '\n%-15s %12s %8s %8s %8s %8s  %s\n' target executions exec/s corpus cov: seconds result
for t in "${targets[@]}"; do
  log=build-fuzz/logs/$t.log
  read -r _ status seconds <"build-fuzz/logs/$t.status"
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  speed=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$log" | tail -1)
  cov=$(grep -oE 'cov: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  corp=$(grep -oE 'corp: [0-9]+' "$log" | tail -1 | cut -d' ' -f2 || true)
  if [ "$status" -eq 0 ]; then
    result=ok
  else
    failed=1
    result="FINDING (exit $status): $(grep -m1 -oE '(ERROR|SUMMARY): .*|invariant broken: .*|Test unit written to .*' "$log" | head -1)"
  fi
  printf '%-15s %12s %8s %8s %8s %8s  %s\n' "$t" "${runs:-?}" "${speed:-?}" "${corp:-?}" "${cov:-?}" "$seconds" "$result"
done
exit $failed
