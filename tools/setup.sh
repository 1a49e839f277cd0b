#!/usr/bin/env bash
# Installs the Debian 12 packages safehands needs (only those missing), configures and builds.
#   tools/setup.sh [--debug] [--sanitize] [--fuzz] [--no-native] [--build-dir DIR] [--target T]
# --sanitize: a separate build-asan/ (RelWithDebInfo, AddressSanitizer + UndefinedBehaviorSanitizer).
# --fuzz: a separate build-fuzz/ of the libFuzzer targets only, with clang 14 (tools/fuzz.sh).
# Idempotent and non-interactive; uses sudo when not root.
set -euo pipefail
cd "$(dirname "$0")/.."

build_type=Release
native=ON
build_dir=build
target=all
sanitize=OFF
fuzz=OFF
while [ $# -gt 0 ]; do
  case "$1" in
    --debug) build_type=Debug; build_dir=build-debug ;;
    --sanitize) build_type=RelWithDebInfo; build_dir=build-asan; sanitize=ON ;;
    --fuzz) build_type=RelWithDebInfo; build_dir=build-fuzz; fuzz=ON; target=fuzz_targets ;;
    --no-native) native=OFF ;;
    --build-dir) build_dir="$2"; shift ;;
    --target) target="$2"; shift ;;
    *) echo "setup.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

# ocl-icd-opencl-dev: oneDNN's CMake package config requires OpenCL (libdnnl-dev only recommends it)
packages=(build-essential cmake ccache pkg-config python3
  libeigen3-dev libfcl-dev libccd-dev
  liburdfdom-dev liburdfdom-headers-dev libconsole-bridge-dev libtinyxml2-dev
  libbenchmark-dev libgtest-dev libmujoco-dev libpng-dev
  libcli11-dev libyaml-cpp-dev nlohmann-json3-dev python3-matplotlib libdnnl-dev ocl-icd-opencl-dev
  pybind11-dev python3-pybind11 python3-dev python3-numpy python3-pytest python3-torch
  libjs-three chromium ffmpeg libopenmpi-dev openmpi-bin)
# the fuzz build: clang with libFuzzer and the sanitizers' runtimes, and LLVM's OpenMP runtime
[ "$fuzz" = ON ] && packages+=(clang-14 libclang-rt-14-dev libomp-14-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup.sh: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd=sudo
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -qq
  $sudo_cmd apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

compiler=()
[ "$fuzz" = ON ] && compiler=(-DCMAKE_CXX_COMPILER=clang++-14)
cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE="$build_type" -DSAFEHANDS_NATIVE="$native" \
  -DSAFEHANDS_SANITIZE="$sanitize" -DSAFEHANDS_FUZZ="$fuzz" "${compiler[@]}" >/dev/null
cmake --build "$build_dir" --target "$target" -j "$(nproc)"

# the Python module, for Debian's /usr/bin/python3: a .pth file puts build/python on its path
if [ "$build_dir" = build ] && [ -d "$build_dir/python/safehands" ]; then
  site=$(/usr/bin/python3 -c 'import sys; print(f"/usr/local/lib/python{sys.version_info.major}.{sys.version_info.minor}/dist-packages")')
  pth="$site/safehands.pth"
  want="$(cd "$build_dir/python" && pwd)"
  if [ "$(cat "$pth" 2>/dev/null)" != "$want" ]; then
    sudo_cmd=""
    [ "$(id -u)" -ne 0 ] && sudo_cmd=sudo
    $sudo_cmd mkdir -p "$site" && echo "$want" | $sudo_cmd tee "$pth" > /dev/null
  fi
fi
