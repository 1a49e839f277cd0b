#!/usr/bin/env bash
# Builds the fuzz targets (clang 14 + libFuzzer, AddressSanitizer, UndefinedBehaviorSanitizer;
# tools/setup.sh --fuzz) and runs each for N seconds (default 60) from its seed corpus
# (tests/fuzz/corpus/<target>) and regression inputs (tests/fuzz/regressions/<target>).
#   tools/fuzz.sh [--seconds N] [TARGET...]      targets: urdf obj config checkpoint
# New interesting inputs go to build-fuzz/corpus/<target>; a crash, a hang (over 10 s on one
# input) or a blow-up (an allocation over 1 GiB, or 2 GiB resident) stops that target, writes
# its input to build-fuzz/artifacts/<target>/ and makes the script fail: commit that input to
# tests/fuzz/regressions/<target>/ with the fix, and the test suite replays it from then on.
# Prints, per target, the executions per second and in total (also in build-fuzz/fuzz_summary.txt).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=60
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --seconds) seconds="$2"; shift ;;
    urdf|obj|config|checkpoint) targets+=("$1") ;;
    *) echo "fuzz.sh: unknown argument $1 (options: --seconds N; targets: urdf obj config checkpoint)" >&2; exit 2 ;;
  esac
  shift
done
[ ${#targets[@]} -eq 0 ] && targets=(urdf obj config checkpoint)

tools/setup.sh --fuzz
summary=build-fuzz/fuzz_summary.txt
printf '%-11s %10s %14s %12s %8s  %s\n' target seconds executions "exec/s" "rss MB" result | tee "$summary"
failed=0
for t in "${targets[@]}"; do
  work=build-fuzz/corpus/$t
  artifacts=build-fuzz/artifacts/$t
  mkdir -p "$work" "$artifacts"
  rm -f "$artifacts"/*  # what is reported below is this run's finding
  regressions=()
  [ -d "tests/fuzz/regressions/$t" ] && regressions=("tests/fuzz/regressions/$t")
  dict=()
  [ -f "tests/fuzz/$t.dict" ] && dict=(-dict="tests/fuzz/$t.dict")
  log=build-fuzz/fuzz_$t.log
  rc=0
  # the checkpoint target writes a seed of this build's format (checkpoint_fuzz.cpp)
  SAFEHANDS_FUZZ_WRITE_SEED="$work/current_format.ckpt" \
    "build-fuzz/tests/fuzz/${t}_fuzz" "$work" "tests/fuzz/corpus/$t" "${regressions[@]}" "${dict[@]}" \
    -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
    -print_final_stats=1 -artifact_prefix="$artifacts/" > "$log" 2>&1 || rc=$?
  stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -1; }
  result=clean
  if [ $rc -ne 0 ]; then
    result="FAILED (exit $rc): $(ls "$artifacts" | tail -1); see $log"
    failed=1
  fi
  printf '%-11s %10s %14s %12s %8s  %s\n' "$t" "$seconds" "$(stat number_of_executed_units)" \
    "$(stat average_exec_per_sec)" "$(stat peak_rss_mb)" "$result" | tee -a "$summary"
done
exit $failed
