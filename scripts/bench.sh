#!/usr/bin/env bash
# How SkelMo stands against its limits and its peers, in one table of ratios measured in one run
# (issue 34): scripts/bench.sh [--out DIR]
#   - the configs/small.yaml training step against the matmul peak measured in the same process,
#     and its split by part (skelmo bench model);
#   - the same step in PyTorch (scripts/bench_twin.py, Debian's python3-torch) against LibTorch,
#     run alternately, the fastest of each;
#   - `skelmo sample` end to end with the bundled model on the demo's clip (every default stage),
#     and on a 43-joint worm of 6,225 vertices, per stage, against the per-case optimization
#     baseline on the same case (skelmo bench sample --optimize);
#   - the renderer's frames/s against Blender Workbench (skelmo bench render);
#   - dataset samples/s and the loader against the step (skelmo bench data);
#   - the sampler's cost across joints (8-128) and frames (16-160).
# Writes DIR/README.md's table (scripts/bench_table.py), DIR/results.json and the runs under
# runs/bench-speed/ (default DIR: experiments/benchmark-speed). A few minutes on 2 cores; timings
# mean nothing while other processes share the cores (the script refuses to start under load).
set -euo pipefail
cd "$(dirname "$0")/.."
out=experiments/benchmark-speed
while (($#)); do
  case $1 in
    --out) out=${2:?--out needs a folder}; shift ;;
    *) echo "scripts/bench.sh: unknown argument '$1' (known: --out DIR)" >&2; exit 2 ;;
  esac
  shift
done

scripts/setup.sh --bench
scripts/build.sh
skelmo=build/skelmo
py=/usr/bin/python3  # Debian's python3, where python3-torch is (a pyenv python3 may come first)
# The cores must be idle: timings mean nothing while other processes share them.
busy=$("$py" - <<'PY'
import time
def idle_total():
    fields = [int(x) for x in open("/proc/stat").readline().split()[1:]]
    return fields[3] + fields[4], sum(fields)
i0, t0 = idle_total(); time.sleep(3); i1, t1 = idle_total()
print(f"{1 - (i1 - i0) / max(1, t1 - t0):.2f}")
PY
)
if "$py" -c "import sys; sys.exit(0 if $busy < 0.2 else 1)"; then :; else
  echo "scripts/bench.sh: the cores are $busy busy with other processes; timings would mean" \
    "nothing: run it on a quiet machine" >&2
  exit 2
fi

runs=runs/bench-speed
rm -rf "$runs"
mkdir -p "$runs" "$out"
set_run() { echo "--set run.dir=$runs --set run.name=$1"; }
reps=2 steps=5

echo "== the training step by part against the matmul peak (both in one process), and the PyTorch twin, alternately"
for i in $(seq "$reps"); do
  $skelmo bench model -c configs/small.yaml --steps "$steps" $(set_run "model-$i") >/dev/null
  "$py" scripts/bench_twin.py --config configs/small.yaml --steps "$steps" \
    --threads "$(nproc)" --json "$runs/twin-$i.json" >/dev/null
  # The twin again with the allocator settings skelmo makes for itself (keep_freed_memory).
  MALLOC_MMAP_MAX_=0 MALLOC_TRIM_THRESHOLD_=1073741824 "$py" scripts/bench_twin.py \
    --config configs/small.yaml --steps "$steps" --threads "$(nproc)" \
    --json "$runs/twin-kept-$i.json" >/dev/null
done

echo "== skelmo sample on the demo's clip (the bundled model, every default stage)"
$skelmo zoo sample --family humanoid --motion walk --seed 7 --frames 40 --out "$runs/demo/character" >/dev/null
$skelmo zoo sample --family humanoid --motion walk --seed 11 --frames 40 --out "$runs/demo/driver" >/dev/null
for i in $(seq "$reps"); do  # its default steps (DDIM-1), and DDIM-50 as the issue's target has it
  $skelmo sample --checkpoint experiments/real-characters/model.pt \
    --asset "$runs/demo/character/character.glb" --video "$runs/demo/driver/video.mp4" \
    --out "$runs/demo/sample-$i" >/dev/null 2>&1
  $skelmo sample --checkpoint experiments/real-characters/model.pt --steps 50 \
    --asset "$runs/demo/character/character.glb" --video "$runs/demo/driver/video.mp4" \
    --out "$runs/demo/ddim50-$i" >/dev/null 2>&1
done

echo "== the sampler per stage against the optimization baseline, on the demo's size and on 43 joints / 6,225 vertices"
$skelmo bench sample -c configs/bundled.yaml --steps 50 --optimize $(set_run sample-24) >/dev/null
$skelmo bench sample -c configs/bundled.yaml --joints 43 --triangles 16000 --steps 50 --optimize \
  $(set_run sample-43) >/dev/null

echo "== the renderer against Blender Workbench, and the dataset's rate"
$skelmo bench render $(set_run render) >/dev/null
$skelmo bench data -c configs/small.yaml --count 64 --batches 10 --steps 3 $(set_run data) >/dev/null

echo "== the sampler's cost across joints (the worm, 4,000 triangles) and frames (the humanoid), DDIM 10"
for j in 8 16 32 64 128; do  # data.max_joints (64) raised: a random model reads any count
  $skelmo bench sample -c configs/bundled.yaml --joints "$j" --triangles 4000 --steps 10 \
    --set data.max_joints=128 $(set_run "joints-$j") >/dev/null
done
for f in 16 40 80 160; do
  $skelmo bench sample -c configs/bundled.yaml --frames "$f" --steps 10 $(set_run "frames-$f") >/dev/null
done

"$py" scripts/bench_table.py "$runs" "$out"
echo "== table: $out/README.md (results.json beside it)"
