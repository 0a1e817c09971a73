#!/usr/bin/env bash
# Configures and builds SkelMo into build/ (Release, Ninja, ccache when present).
# Extra arguments go to CMake, e.g. -DCMAKE_PREFIX_PATH=/opt/libtorch for another LibTorch.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build/build.ninja ]] || (($#)); then
  cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
fi
start=$SECONDS
cmake --build build
echo "[build] done in $((SECONDS - start)) s: build/skelmo"
