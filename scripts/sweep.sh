#!/usr/bin/env bash
# An ablation sweep (paper Table 2): trains the full model and one variant per overlay with the same
# seed, data and budget, evaluates each with the same protocol (skelmo eval), and writes
# experiments/<name>/: README.md (the exact commands, the results table and each variant's paired
# difference from the full model, by scripts/sweep_tables.py), results-<variant>.md,
# results-<variant>.json and curves-<variant>.png. Run directories go to runs/<name>-<variant>;
# an interrupted sweep continues where it stopped: training resumes, and a variant whose results are
# already in experiments/<name>/ is kept, so a sweep spans machines once those results are committed.
# experiments/<name>/budget records the budget; a sweep asking another budget of the same folder stops.
#
#   scripts/sweep.sh [--name ablations] [--base configs/small.yaml] [--data datasets/zoo-small]
#                    [--steps N] [--limit 100] [--set KEY=VALUE ...] configs/ablations/*.yaml
# --set applies to every variant (e.g. --set eval.steps=10); it is part of the recorded budget.
set -euo pipefail
cd "$(dirname "$0")/.."
name=ablations base=configs/small.yaml data=datasets/zoo-small steps="" limit=100 sets=()
while (($#)) && [[ $1 == --* ]]; do
  case $1 in
    --name) name=$2 ;;
    --base) base=$2 ;;
    --data) data=$2 ;;
    --steps) steps=$2 ;;
    --limit) limit=$2 ;;
    --set) sets+=(--set "$2") ;;
    *) echo "sweep.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift 2
done
(($#)) || { echo "sweep.sh: give the overlays, e.g. configs/ablations/*.yaml" >&2; exit 2; }
for overlay in "$@"; do
  [[ -f $overlay ]] || { echo "sweep.sh: $overlay: no such file" >&2; exit 2; }
done
[[ -f $data/manifest.json ]] || {
  echo "sweep.sh: $data: no finished dataset (build it: build/skelmo dataset build -c $base --out $data)" >&2
  exit 2
}
skelmo=build/skelmo
[[ -x $skelmo ]] || scripts/build.sh
out=experiments/$name
mkdir -p "$out"
budget=(--set "data.root=$data")
[[ -n $steps ]] && budget+=(--set "train.steps=$steps")
budget+=("${sets[@]}")
recorded="base=$base data=$data steps=${steps:-config} limit=$limit ${sets[*]}"
if [[ -f $out/budget && $(<"$out/budget") != "$recorded" ]]; then
  echo "sweep.sh: $out/budget: made with '$(<"$out/budget")', this sweep asks '$recorded'" \
    "(remove $out/results-* and $out/budget to start over)" >&2
  exit 2
fi
echo "$recorded" >"$out/budget"

commands=()
run() {  # prints and records a command, then runs it
  commands+=("$*")
  echo "+ $*"
  "$@"
}
variant() {  # variant NAME [OVERLAY]
  local variant=$1 overlay=${2:-} layers=(-c "$base") dir=runs/$name-$1
  [[ -n $overlay ]] && layers+=(-c "$overlay")
  if [[ -f $out/results-$variant.json && -f $out/curves-$variant.png ]]; then
    echo "[sweep] $variant: results kept ($out/results-$variant.json)"
    return
  fi
  if [[ -f $dir/config.yaml ]]; then
    run $skelmo train --run-dir "$dir" --resume
  else
    run $skelmo train "${layers[@]}" "${budget[@]}" --run-dir "$dir"
  fi
  if [[ ! -f $out/results-$variant.json ]]; then
    run $skelmo eval --run "$dir" --methods model --limit "$limit" --out "$dir/eval"
    cp "$dir/eval/results.json" "$out/results-$variant.json"
    cp "$dir/eval/results.md" "$out/results-$variant.md"
  fi
  cp "$dir/curves.png" "$out/curves-$variant.png"
}

variant full
for overlay in "$@"; do variant "$(basename "$overlay" .yaml)" "$overlay"; done

{
  echo "# Ablation sweep: $name"
  echo
  echo "Base config \`$base\`, data \`$data\`, the same seed and budget for every variant; each"
  echo "evaluated with \`skelmo eval\` on the same $limit test cases (model after IK; tables by"
  echo "\`scripts/sweep_tables.py $out\`)."
  echo
  /usr/bin/python3 scripts/sweep_tables.py "$out"
  echo
  echo "Regenerate (resumes what is done):"
  echo
  echo '```'
  echo "scripts/sweep.sh --name $name --base $base --data $data ${steps:+--steps $steps }--limit $limit ${sets[*]} $*"
  echo '```'
  echo
  echo "Commands run by the last invocation:"
  echo
  echo '```'
  printf '%s\n' "${commands[@]}"
  echo '```'
} >"$out/README.md"
echo "[sweep] $out/README.md"
