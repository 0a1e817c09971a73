#!/usr/bin/env bash
# The main job on a built-in default: sets up the machine, builds, and runs what exists so far.
# The built-ins are made from seeds, so nothing binary is bundled: a procedural quadruped and its
# walking driving video stand for "a user's rigged character" and "a user's video".
# When the trained model and the sampler land, this animates that character from that video.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
out=runs/demo-$(date +%Y%m%d-%H%M%S)
skelmo=build/skelmo

echo
echo "== 1. A built-in character and driving video (procedural quadruped, seed 7, walking) =="
$skelmo zoo sample --family quadruped --motion walk --seed 7 --out "$out/character"

echo
echo "== 2. What SkelMo reads from the character's GLB =="
$skelmo info "$out/character/character.glb" | grep -vE '^  [0-9]+ '

echo
echo "== 3. The GLB's clip rendered again, from the side =="
$skelmo render "$out/character/character.glb" --view side --no-png --out "$out/side"

echo
echo "== 4. The zoo: two characters of each of its 10 families =="
$skelmo zoo sheet --per-family 2 --out "$out/zoo.png"

echo
echo "== 5. This machine's matmul rate (BLAS check; the peak model benchmarks report against) =="
$skelmo bench matmul --sizes 512 --seconds 0.3 --set run.dir="$out" --set run.name=matmul | tail -3

cat <<TXT

== What the demo did ==
- made a rigged, textured quadruped and a 40-frame walk from seed 7, and wrote them as
  $out/character/character.glb (open it in Blender), with its front-view driving video
  (video.mp4, frames/), the camera and ground-truth joints (camera.json, joints.json) and
  preview.mp4 (video beside skeleton);
- imported that GLB back (skelmo info) and rendered its clip from the side: $out/side/video.mp4;
- drew a contact sheet of the procedural zoo: $out/zoo.png;
- measured float32 GEMM: $out/matmul/results.md.
Animating a character from a video needs the trained model and the sampler, which are still
being built (README.md, "Status"); this script will run that job when they land.
TXT
