#!/usr/bin/env bash
# Sets up the machine, builds, and runs every test (CTest over the Catch2 binary).
#   scripts/test.sh             the Release build's suite (build/), then a brief fuzz pass over
#                               every file reader (scripts/fuzz.sh all 10: clang's build-fuzz/,
#                               10 s per target, the committed regressions replayed first)
#   scripts/test.sh --no-fuzz   the suite alone
#   scripts/test.sh --sanitize  the same suite built with ASan + UBSan (preset `asan`, build-asan/)
set -euo pipefail
cd "$(dirname "$0")/.."
sanitize=0 fuzz=1
for option in "$@"; do
  case $option in
    --sanitize) sanitize=1 ;;
    --no-fuzz) fuzz=0 ;;
    *) echo "scripts/test.sh: unknown option '$option' (known: --sanitize, --no-fuzz)" >&2; exit 2 ;;
  esac
done
scripts/setup.sh
if ((sanitize)); then
  [[ -f build-asan/build.ninja ]] || cmake --preset asan >/dev/null
  cmake --build --preset asan
  start=$SECONDS
  # Any report fails its test: UBSan stops at the first (-fno-sanitize-recover), ASan always.
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:strict_string_checks=1:check_initialization_order=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
  ctest --preset asan -j"$(nproc)"
  echo "[test] all tests passed under ASan + UBSan in $((SECONDS - start)) s"
  exit 0
fi
scripts/build.sh
start=$SECONDS
(cd build && ctest -j"$(nproc)" --output-on-failure)
echo "[test] all tests passed in $((SECONDS - start)) s"
if ((fuzz)); then
  start=$SECONDS
  scripts/fuzz.sh all 10
  echo "[test] every fuzz target ran 10 s with no finding ($((SECONDS - start)) s with its build)"
fi
