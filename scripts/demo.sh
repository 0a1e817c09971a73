#!/usr/bin/env bash
# The main job on a built-in default: sets up the machine, builds, and runs what exists so far.
# Today that is the framework's foundation: the resolved config of the CPU model, and a benchmark
# of this machine's matmul rate (the figure every model benchmark reports against).
# When the sampler lands, this animates the bundled character from the bundled video.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
run_dir=runs/demo-$(date +%Y%m%d-%H%M%S)

echo
echo "== 1. The config the CPU model runs with (configs/small.yaml over configs/base.yaml) =="
build/skelmo config -c configs/small.yaml | grep -E '^[a-z]|^  (dim|blocks|frames|image_size|steps|lr):'

echo
echo "== 2. This machine's float32 matmul rate (the peak that model benchmarks report against) =="
build/skelmo bench matmul -c configs/small.yaml --sizes 256,1024 --seconds 0.5 \
  --set run.dir="$(dirname "$run_dir")" --set run.name="$(basename "$run_dir")"

cat <<TXT

== What the demo did ==
- resolved configs/small.yaml (layered over configs/base.yaml) and printed its main keys;
- measured float32 GEMM on 1 and all cores and wrote the figures to $run_dir/results.json,
  with the resolved config, its layers, the git commit and the LibTorch version beside them.
Animating a character from a video needs the model, the data and the sampler, which are still
being built (see README.md, "Status"); this script will run that job when they land.
TXT
