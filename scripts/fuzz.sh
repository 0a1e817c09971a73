#!/usr/bin/env bash
# Fuzzes the readers of files users hand SkelMo (tests/fuzz/README.md):
#   scripts/fuzz.sh TARGET SECONDS   one target (bvh, config, dataset_shard, dds, gltf, pmd,
#                                    psa, tensor_file) for SECONDS
#   scripts/fuzz.sh all SECONDS      each target in turn, SECONDS each
#   scripts/fuzz.sh TARGET SECONDS -fork=1 -ignore_crashes=1   further arguments go to libFuzzer
#                                    (these two go on past a known, open finding)
# Configures and builds build-fuzz/ (preset `fuzz`, clang) when needed, writes the seed corpora
# with the project's writers, and keeps each target's corpus in build-fuzz/corpus/<target>.
# A finding (crash, other exception, sanitizer report, hang over 10 s, over 2 GB, leak) is saved
# in build-fuzz/findings/<target>/ and makes the exit code non-zero.
set -euo pipefail

# The whole script is one function, read before it runs: editing the file during a long run
# does not change the run.
main() {
  cd "$(dirname "$0")/.."
  local targets=(bvh config dataset_shard dds gltf pmd psa tensor_file)
  usage="usage: scripts/fuzz.sh TARGET|all SECONDS [-libfuzzer_flag=value ...] (targets: ${targets[*]})"
  if (($# < 2)); then echo "scripts/fuzz.sh: expected 2 arguments, got $#; $usage" >&2; exit 2; fi
  if [[ $1 == all ]]; then
    run=("${targets[@]}")
  elif [[ " ${targets[*]} " == *" $1 "* ]]; then
    run=("$1")
  else
    echo "scripts/fuzz.sh: unknown target '$1'; $usage" >&2; exit 2
  fi
  if ! [[ $2 =~ ^[1-9][0-9]*$ ]]; then
    echo "scripts/fuzz.sh: SECONDS must be a positive whole number, not '$2'; $usage" >&2; exit 2
  fi
  seconds=$2
  local extra=("${@:3}") flag
  for flag in "${extra[@]}"; do
    [[ $flag == -* ]] || { echo "scripts/fuzz.sh: '$flag' is not a libFuzzer flag (-name=value); $usage" >&2; exit 2; }
  done

  scripts/setup.sh --fuzz
  [[ -f build-fuzz/build.ninja ]] || cmake --preset fuzz >/dev/null
  cmake --build --preset fuzz
  rm -rf build-fuzz/seeds
  build-fuzz/tests/fuzz/skelmo_fuzz_seeds build-fuzz/seeds configs

  status=0
  for target in "${run[@]}"; do
    corpus=build-fuzz/corpus/$target findings=build-fuzz/findings/$target
    log=build-fuzz/logs/$target.log
    mkdir -p "$corpus" "$findings" build-fuzz/logs
    # The first folder receives new inputs; the seeds and the committed regressions are read too.
    inputs=("$corpus" "build-fuzz/seeds/$target")
    [[ -d tests/fuzz/regressions/$target ]] && inputs+=("tests/fuzz/regressions/$target")
    echo "[fuzz] $target for $seconds s (log: $log)"
    rc=0 before=$(find "$findings" -type f | wc -l)
    UBSAN_OPTIONS=print_stacktrace=1 build-fuzz/tests/fuzz/fuzz_"$target" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
      -print_final_stats=1 -artifact_prefix="$findings/" "${extra[@]}" "${inputs[@]}" >"$log" 2>&1 || rc=$?
    # The last status line (executions, coverage, features, corpus) and the total executions.
    grep -E '^#[0-9]+' "$log" | tail -1 || true
    grep -E '^stat::number_of_executed_units' "$log" || true
    # -ignore_crashes goes on past a finding and exits 0: a new file in $findings is one too.
    if ((rc)) || (($(find "$findings" -type f | wc -l) > before)); then
      echo "[fuzz] $target: FINDING (exit $rc), input in $findings/; report:" >&2
      grep -E '^==[0-9]+==|^SUMMARY|terminate called|what\(\):' "$log" | head -5 >&2 || true
      status=1
    fi
  done
  exit $status
}
main "$@"
