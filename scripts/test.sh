#!/usr/bin/env bash
# Sets up the machine, builds, and runs every test (CTest over the Catch2 binary).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
start=$SECONDS
(cd build && ctest -j"$(nproc)" --output-on-failure)
echo "[test] all tests passed in $((SECONDS - start)) s"
