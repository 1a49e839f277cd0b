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
ctest --test-dir "$build_dir" --output-on-failure -j "$(nproc)"
