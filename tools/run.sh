#!/usr/bin/env bash
# README command 1: set up, build, and run the main job with its defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh --target safehands
build/tools/safehands simulate "$@"
