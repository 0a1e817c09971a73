#!/usr/bin/env bash
# Installs everything SkelMo needs on Debian 12, as root, non-interactively. Safe to run again:
# packages already present are skipped, and the BLAS selection is re-applied.
#   scripts/setup.sh          build, test and run
#   scripts/setup.sh --bench  also Blender (headless, under Xvfb) for `skelmo bench render`, and
#                             PyTorch (python3-torch) for the twin of scripts/bench.sh
#   scripts/setup.sh --real-data  also the game 0 A.D.'s art (0ad-data, 1.4 GB) for
#                             `skelmo import 0ad`, and Assimp's test models and converter
#                             (assimp-testmodels, assimp-utils) that the [assimp] tests compare
#                             with (they skip with a message without them)
#   scripts/setup.sh --fuzz   also clang and its libFuzzer runtime for scripts/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build ccache git pkg-config
  libtorch-dev libgloo-dev libopenblas0-openmp libblas-dev
  libopencv-dev libyaml-cpp-dev libspdlog-dev catch2 libtinygltf-dev
  nlohmann-json3-dev libcli11-dev libeigen3-dev libbenchmark-dev
  libzip-dev libpugixml-dev libsquish-dev zlib1g-dev libassimp-dev
  ffmpeg python3 universal-ctags
)
for option in "$@"; do
  case $option in
    --bench) packages+=(blender xvfb xauth libgl1-mesa-dri python3-numpy python3-torch python3-yaml) ;;
    --real-data) packages+=(0ad-data assimp-testmodels assimp-utils) ;;
    --fuzz) packages+=(clang libclang-rt-14-dev) ;;  # Debian 12's clang is 14
    *) echo "scripts/setup.sh: unknown option '$option' (known: --bench, --real-data, --fuzz)" >&2; exit 2 ;;
  esac
done
# Node.js may come from another source than Debian (its npm then conflicts with Debian's npm).
command -v npm >/dev/null || packages+=(nodejs npm)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "[setup] installing: ${missing[*]}"
  sudo=""; [[ $(id -u) -eq 0 ]] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "[setup] system packages present"
fi

# libtorch links the generic BLAS; the reference one is ~30x slower than OpenBLAS, and OpenBLAS's
# pthread variant ignores at::set_num_threads and oversubscribes the cores. Select the OpenMP one.
arch=$(dpkg-architecture -qDEB_HOST_MULTIARCH 2>/dev/null || echo x86_64-linux-gnu)
for lib in libblas.so.3 liblapack.so.3; do
  target=$(ls /usr/lib/"$arch"/openblas-openmp/"$lib" 2>/dev/null || true)
  if [[ -n $target ]]; then
    ${sudo:-} update-alternatives --quiet --set "$lib-$arch" "$target"
  fi
done

# Node packages the tests use (the Khronos glTF validator), pinned in package-lock.json.
if [[ -f tests/tools/package.json ]] && [[ ! -d tests/tools/node_modules/gltf-validator ]]; then
  echo "[setup] installing node test tools"
  (cd tests/tools && npm ci --silent --no-audit --no-fund)
fi
echo "[setup] done"
