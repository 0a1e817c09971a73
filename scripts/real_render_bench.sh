#!/usr/bin/env bash
# The real-render benchmark (issue 31): the imported test characters rendered by Blender, a camera
# per case 1.5-4 away with a 35-85 mm lens (not framed on the character), from the front, at 45
# degrees and from the side (the motion turned by --heading, the truth with it), scored against
# the rest pose held and the optimization baseline, raw and root-aligned, with swapped videos.
# Writes OUT/h0, OUT/h45, OUT/h90 (each `skelmo eval`'s results.json, results.md, contact.png) and
# OUT/README.md (scripts/views_table.py: one table over the views). A view whose results.json is
# already there is kept, so an interrupted run continues.
#
#   scripts/real_render_bench.sh CHECKPOINT OUT [--limit 40] [--methods model,static,optimize]
#                                [--renderer blender] [--set KEY=VALUE ...]
# Needs scripts/setup.sh --real-data --bench and `skelmo import 0ad --out datasets/0ad`; SKELMO=FILE
# runs another skelmo binary (a copy, so that rebuilding build/ meanwhile does not change it).
set -euo pipefail
cd "$(dirname "$0")/.."
(($# >= 2)) || { echo "real_render_bench.sh: give CHECKPOINT OUT" >&2; exit 2; }
checkpoint=$1 out=$2
shift 2
limit=40 methods=model,static,optimize renderer=blender sets=()
while (($#)); do
  case $1 in
    --limit) limit=$2 ;;
    --methods) methods=$2 ;;
    --renderer) renderer=$2 ;;
    --set) sets+=(--set "$2") ;;
    *) echo "real_render_bench.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift 2
done
[[ -f $checkpoint ]] || { echo "real_render_bench.sh: $checkpoint: no such checkpoint" >&2; exit 2; }
for heading in 0 45 90; do
  dir=$out/h$heading
  [[ -f $dir/results.json ]] && { echo "$dir: done earlier, kept"; continue; }
  "${SKELMO:-build/skelmo}" eval --source real --set eval.real_root=datasets/0ad --set run.threads=1 \
    --limit "$limit" --checkpoint "$checkpoint" --methods "$methods" --renderer "$renderer" \
    --heading "$heading" "${sets[@]}" --out "$dir"
done
/usr/bin/python3 scripts/views_table.py "$out"/h0 "$out"/h45 "$out"/h90 > "$out/README.md"
echo "real_render_bench.sh: $out/README.md"
