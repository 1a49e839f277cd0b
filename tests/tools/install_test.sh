#!/usr/bin/env bash
# A moved or installed binary finds its models and configs (robots/paths.hpp): cmake --install into
# a temporary prefix, then the installed safehands reports the install's data and trains from it;
# with SAFEHANDS_DATA set it uses that folder instead.
#   install_test.sh BUILD_DIR
set -euo pipefail
build=$1
prefix=$(mktemp -d)
trap 'rm -rf "$prefix"' EXIT
cmake --install "$build" --prefix "$prefix" > /dev/null
exe="$prefix/bin/safehands"
"$exe" --version | tee "$prefix/version.txt"
grep -q "models $prefix/share/safehands/models, configs $prefix/share/safehands/configs (install)" "$prefix/version.txt"
"$exe" train --task close_door --num-envs 2 --iterations 1 --set train.rollout=2 --run-dir "$prefix/run" > /dev/null
test -f "$prefix/run/progress.csv"
grep -q "(install)" "$prefix/run/meta.json"
mkdir -p "$prefix/elsewhere"
cp -r "$prefix/share/safehands/models" "$prefix/share/safehands/configs" "$prefix/elsewhere/"
SAFEHANDS_DATA="$prefix/elsewhere" "$exe" --version | grep -q "models $prefix/elsewhere/models, configs $prefix/elsewhere/configs (SAFEHANDS_DATA)"
echo "install test passed"
