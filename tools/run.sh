#!/usr/bin/env bash
# README command 1: set up, build, and run the main job with its defaults: MACPAO on Hand Over
# (configs/tasks/hand_over.yaml: 256 envs, 3900 iterations, about 10 minutes on 2 cores). It
# writes runs/hand_over/macpao/seed-1-<time>/ and names its curves.png at the end.
# Arguments are passed to `safehands train` (see `safehands train --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --target safehands
build/tools/safehands train --task hand_over --algo macpao "$@"
