#!/usr/bin/env bash
# Runs the benchmark suites one after the other and regenerates docs/performance.md from their
# JSON (tools/perf_report.py). Run it on a quiet machine: no build or training beside it.
#   tools/benchmarks.sh [--quick] [--only engine|contact|env|learner|mpi|python]
set -euo pipefail
cd "$(dirname "$0")/.."
quick=0
only=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --only) only="$2"; shift ;;
    *) echo "benchmarks.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done
tools/setup.sh > /dev/null
out=docs/performance
mkdir -p "$out"
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2 | sed 's/^ *//')
# the model name alone does not tell machines apart ("AMD EPYC"): name the vector extensions too
flags=$(grep -m1 "^flags" /proc/cpuinfo)
simd=AVX2
case "$flags" in *avx512f*) simd=AVX-512 ;; esac
case "$flags" in *avx512_bf16*) simd="$simd, AVX512_BF16" ;; esac
cpu="$cpu ($simd)"
build=$(build/tools/safehands --version | sed -n 's/^  build //p; s/^  commit /commit /p' | paste -sd ';' -)
# records the command, the CPU and the build beside a suite's own context in its JSON
tag() {  # json command
  python3 - "$1" "$2" "$cpu" "$build" <<'PY'
import json, sys
path, cmd, cpu, build = sys.argv[1:]
d = json.load(open(path))
d.update(safehands_command=cmd, safehands_cpu=cpu, safehands_build=build)
json.dump(d, open(path, "w"), indent=1)
PY
}
run() {  # suite binary min_time [filter]
  local suite=$1 bin=$2 min=$3 filter=${4:-.}
  [ -n "$only" ] && [ "$only" != "$suite" ] && return
  [ $quick = 1 ] && min=0.01
  local cmd="build/bench/$bin --benchmark_min_time=$min --benchmark_filter='$filter'"
  echo "running $cmd" >&2
  eval "$cmd --benchmark_out=$out/$suite.json --benchmark_out_format=json" > /dev/null
  tag "$out/$suite.json" "$cmd"
}
script() {  # suite script-and-arguments: a Python benchmark writing its own JSON
  local suite=$1
  shift
  [ -n "$only" ] && [ "$only" != "$suite" ] && return
  echo "running $*" >&2
  /usr/bin/python3 "$@" --json "$out/$suite.json" > /dev/null
  tag "$out/$suite.json" "/usr/bin/python3 $*"
}
run engine engine_bench 0.3 'BM_Step|BM_MujocoStep'
run contact contact_bench 0.5 'BM_ContactStep|BM_MujocoContactStep'
run env env_bench 1
run learner learner_bench 0.5
script mpi bench/mpi_bench.py --iterations "$([ $quick = 1 ] && echo 8 || echo 40)"
script python bench/python_bench.py --seconds "$([ $quick = 1 ] && echo 0.2 || echo 3)"
python3 tools/perf_report.py
