#!/usr/bin/env bash
# Runs every libFuzzer target of the fuzz build (make fuzz) for SECONDS each, from the
# committed seed corpus (test/fuzz/corpus/<target>) plus what earlier runs found
# (BUILD_DIR/corpus/<target>); crashes go to BUILD_DIR/artifacts/<target>/. Prints, per
# target, executions per second, coverage and the crashes found; exits 1 on a crash.
#   usage: tools/fuzz.sh BUILD_DIR SECONDS [TARGET...]   (default: every target)
set -uo pipefail
build=$1 seconds=$2
shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(detector yaml messages stargazer)
root=$(cd "$(dirname "$0")/.." && pwd)
status=0
# Input size: the detector's seeds are 240 x 180 images, the others small documents.
declare -A max_len=([detector]=131072 [yaml]=16384 [messages]=65536 [stargazer]=4096)
for target in "${targets[@]}"; do
  binary=$build/test/fuzz/fuzz_$target
  [ -x "$binary" ] || { echo "fuzz: $binary is not built (cmake --build --preset fuzz)"; exit 1; }
  corpus=$build/corpus/$target artifacts=$build/artifacts/$target/
  mkdir -p "$corpus" "$artifacts"
  log=$build/fuzz_$target.log
  started=$(date +%s)
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
    "$binary" -max_total_time="$seconds" -max_len="${max_len[$target]}" -timeout=25 \
    -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="$artifacts" \
    "$corpus" "$root/test/fuzz/corpus/$target" >"$log" 2>&1
  result=$?
  took=$(( $(date +%s) - started ))
  (( took > 0 )) || took=1
  runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  features=$(grep -o 'ft: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*')
  crashes=$(find "$artifacts" -type f | wc -l)
  printf 'figure: fuzz_%s: %s runs in %s s (%s per second), coverage %s edges, %s features, corpus %s, %s crash files\n' \
    "$target" "${runs:-0}" "$took" "$(( ${runs:-0} / took ))" "${cov:-?}" "${features:-?}" \
    "$(find "$corpus" -type f | wc -l)" "$crashes"
  if [ "$result" -ne 0 ]; then
    echo "FAIL: fuzz_$target exited $result; its log: $log"
    grep -m 20 -E "ERROR|SUMMARY|#[0-9]+ 0x" "$log"
    status=1
  fi
done
exit "$status"
