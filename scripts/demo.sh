#!/usr/bin/env bash
# The main job on a built-in default: sets up the machine, builds, and animates a rigged
# character from a driving video with the bundled model (experiments/real-characters/model.pt:
# the zoo model small-v23 fine-tuned 250 steps on the zoo and the game 0 A.D.'s characters, run
# real-v1; see experiments/real-characters/README.md).
# The character and the video are made from seeds (nothing else binary is bundled): a procedural
# humanoid stands for "a user's rigged character", another humanoid's walk for "a user's video".
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
out=runs/demo-$(date +%Y%m%d-%H%M%S)
skelmo=build/skelmo
model=experiments/real-characters/model.pt

echo
echo "== 1. A rigged character (procedural humanoid, seed 7) and a driving video (another humanoid walking, seed 11) =="
$skelmo zoo sample --family humanoid --motion walk --seed 7 --frames 40 --out "$out/character"
$skelmo zoo sample --family humanoid --motion walk --seed 11 --frames 40 --out "$out/driver"

echo
echo "== 2. What SkelMo reads from the character's GLB =="
$skelmo info "$out/character/character.glb" | grep -vE '^  [0-9]+ '

echo
echo "== 3. Animate the character like the thing in the video =="
$skelmo sample --checkpoint "$model" --asset "$out/character/character.glb" \
  --video "$out/driver/video.mp4" --out "$out/animated"

cat <<TXT

== What the demo did ==
- made a rigged, textured humanoid ($out/character/character.glb) and, from another humanoid, a
  40-frame front-view walking video ($out/driver/video.mp4);
- ran the sampler with the bundled model: it read the character, rendered its views for the
  texture features, read and normalized the video, sampled the motion with DDIM in overlapping
  windows, fitted rotations by IK and wrote
    $out/animated/animated.glb   the character with the new clip: open it in Blender
    $out/animated/preview.mp4    driving video | result | skeleton, side by side
    $out/animated/motion.bvh, joints.json, sample.json (settings and time per stage).
The bundled model is small and short-trained on CPU; how closely it follows a video is measured in
experiments/real-characters/README.md and experiments/small-zoo/README.md (read them before
trusting the motion). Your own files:
  $skelmo sample --checkpoint $model --asset YOUR.glb --video YOUR.mp4 --out OUT
TXT
