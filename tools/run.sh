#!/usr/bin/env bash
# README command 1: set up, build, and run the main job with its defaults: a short MACPAO
# training run on Hand Over that writes runs/hand_over/macpao/latest/{progress.csv,curves.png}.
# Arguments are passed to `safehands train` (see `safehands train --help`).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --target safehands
build/tools/safehands train --task hand_over --algo macpao --envs 256 --iterations 40 \
  --out runs/hand_over/macpao/latest "$@"
