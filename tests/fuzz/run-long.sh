#!/usr/bin/env bash
# Long fuzz runs: every libFuzzer target of a fuzzing build, one after
# another, to RUNS inputs each (default 10^6), reniced so other work goes on.
#   tests/fuzz/run-long.sh [BUILD_DIR] [RUNS]
#   FUZZ_TARGETS="fuzz_catalog fuzz_detector" tests/fuzz/run-long.sh ...
# BUILD_DIR is a build configured with -Dfuzzing=true (default build-asan).
# Per target, under BUILD_DIR/tests/fuzz/long/: <name>-corpus/ (seeded from
# the repo corpus, which is only read), <name>.log, crashes in
# crashes-<name>/. Ends with one line per target: inputs, crashes, exec/s,
# corpus size; exits 1 if any target crashed or did not finish.
set -uo pipefail
cd "$(dirname "$0")/../.."
BUILD_DIR=${1:-build-asan}
RUNS=${2:-1000000}
NICE=${FUZZ_NICE:-10}
TARGETS=${FUZZ_TARGETS:-"fuzz_catalog fuzz_world_map fuzz_correspondences fuzz_calibration fuzz_detection_lines fuzz_detector"}
out="$BUILD_DIR/tests/fuzz/long"
mkdir -p "$out"
# A leak report would end the run like a crash; parsers must not leak.
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}

# The detector target takes width and height from its first bytes: here at
# most 64x64 (POSCOM_FUZZ_MAX_SIDE), and its inputs at most one such image.
# The detector target's coverage map is large (~28000 features): with
# libFuzzer's entropic schedule, updating the feature frequencies took 62 %
# of the run (perf) and held it at 120-200 inputs/s; without it, ~750/s.
extra_flags() {
  case "$1" in
    fuzz_detector) echo -entropic=0 ;;
    *) echo ;;
  esac
}

max_len() {
  case "$1" in
    fuzz_detector) echo 4100 ;; # 4 header bytes + 64x64 pixels
    *) echo 20000 ;;
  esac
}

summary=()
status=0
for t in $TARGETS; do
  exe="$BUILD_DIR/tests/fuzz/$t"
  seeds="tests/fuzz/corpus/${t#fuzz_}"
  if [ ! -x "$exe" ]; then
    echo "run-long: $exe not built (configure with -Dfuzzing=true)" >&2
    summary+=("$t: not built"); status=1; continue
  fi
  corpus="$out/$t-corpus"; crashes="$out/crashes-$t"
  # Reproducers of an earlier run are kept aside, so the count is this run's.
  if [ -d "$crashes" ] && [ -n "$(ls -A "$crashes")" ]; then
    mkdir -p "$crashes.old" && mv "$crashes"/* "$crashes.old"/
  fi
  mkdir -p "$corpus" "$crashes"
  log="$out/$t.log"
  echo "== $t: $RUNS inputs (log $log)"
  start=$(date +%s)
  POSCOM_FUZZ_MAX_SIDE=${POSCOM_FUZZ_MAX_SIDE:-64} nice -n "$NICE" "$exe" -runs="$RUNS" -max_len="$(max_len "$t")" $(extra_flags "$t") \
    -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -error_exitcode=1 \
    -artifact_prefix="$crashes/" "$corpus" "$seeds" >"$log" 2>&1
  rc=$?
  secs=$(( $(date +%s) - start ))
  inputs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$')
  eps=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$')
  n_crash=$(find "$crashes" -type f | wc -l)
  n_corpus=$(find "$corpus" -type f | wc -l)
  line="$t: ${inputs:-?} inputs, $n_crash crashes, ${eps:-?} exec/s, corpus $n_corpus files, ${secs} s, exit $rc"
  echo "$line"
  summary+=("$line")
  if [ "$rc" -ne 0 ] || [ "$n_crash" -ne 0 ] || [ "${inputs:-0}" -lt "$RUNS" ]; then
    status=1
    grep -m3 -E 'ERROR|runtime error|SUMMARY' "$log" || true
  fi
done
echo "== summary"
printf '%s\n' "${summary[@]}"
exit $status
