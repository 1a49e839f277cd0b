#!/usr/bin/env bash
# README command 2: set up, build, and run the whole test suite (Release; --debug for Debug;
# --sanitize for the AddressSanitizer + UndefinedBehaviorSanitizer build in build-asan/).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh "$@"
build_dir=build
for a in "$@"; do
  [ "$a" = "--debug" ] && build_dir=build-debug
  [ "$a" = "--sanitize" ] && build_dir=build-asan
done
skip=()
# under the sanitizers, tests that take minutes there are skipped by name (they run in the
# Release suite): the point-mass learning test trains 24 short runs
[ "$build_dir" = build-asan ] && skip=(-E '^Learning\.SafeLearnersMeetTheLimitAndHappoDoesNot$')
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)" "${skip[@]}"
