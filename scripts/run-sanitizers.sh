#!/usr/bin/env bash
# The test suite again under AddressSanitizer and UndefinedBehaviorSanitizer, then every
# libFuzzer target for a bounded time from its committed corpus. Builds with
# clang into build-sanitize/ (-O1, line tables only: fast enough to run the e2e tests,
# and reports name file and line; the benchmarks are built too, not run). Called by
# scripts/run-tests.sh; idempotent.
# `--fuzz-only` skips the test suite. Environment: SILHOUETTE_FUZZ_SECONDS (per target,
# default 30). Fuzz statistics go to
# build-sanitize/fuzz/summary.txt; a crash's input is kept in build-sanitize/fuzz/<target>/
# and fails the run (add it to fuzz/regressions/<target>/ once fixed).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --test
CC=clang CXX=clang++ cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=None \
  -DCMAKE_C_FLAGS="-O1 -gline-tables-only" -DCMAKE_CXX_FLAGS="-O1 -gline-tables-only" \
  -DSILHOUETTE_SANITIZE=address,undefined -DSILHOUETTE_BUILD_FUZZERS=ON \
  -DSILHOUETTE_WITH_ROS=ON >/dev/null
ninja -C build-sanitize -j"$(nproc)"

# LeakSanitizer on: a leak fails the test (or the fuzz target) like any other ASan error;
# scripts/lsan.supp names the one other library's leak it tolerates (c-ares). Any
# undefined behaviour aborts the test too.
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:detect_stack_use_after_return=0
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
if [[ "${1:-}" != "--fuzz-only" ]]; then
  # A hung test fails after 10 min instead of using up CI's time (the slowest, the 50
  # SIGKILLs of fault_tolerance_e2e_test, takes ~2 min under ASan).
  ctest --test-dir build-sanitize --output-on-failure --timeout 600 -j"$(nproc)"
fi

seconds=${SILHOUETTE_FUZZ_SECONDS:-30}
out=build-sanitize/fuzz
mkdir -p "$out"
: >"$out/summary.txt"
failed=0
for target in fuzz_read_3dtk fuzz_read_pcd fuzz_read_ply fuzz_read_kitti fuzz_decode_image \
  fuzz_convert_requests; do
  work="$out/$target"
  rm -rf "$work"
  mkdir -p "$work/corpus"
  # New inputs go to the work copy; the committed corpus is only read. A fixed seed: a
  # run explores the same inputs first wherever it runs.
  if ! "build-sanitize/bin/$target" "$work/corpus" "fuzz/corpus/$target" \
    -seed=1 -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$work/" >"$work/log.txt" 2>&1; then
    failed=1
    echo "FAIL: $target found a crash; input and log in $work/" >&2
    tail -40 "$work/log.txt" >&2
  fi
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$work/log.txt" | tail -1 |
    grep -o '[0-9]*$' || echo 0)
  crashes=$(find "$work" -maxdepth 1 -name 'crash-*' -o -maxdepth 1 -name 'oom-*' \
    -o -maxdepth 1 -name 'timeout-*' | wc -l)
  corpus=$(find "$work/corpus" -type f | wc -l)
  printf '%-24s %6ss %10s execs %6s corpus files %3s crashes\n' "$target" "$seconds" "$execs" \
    "$corpus" "$crashes" | tee -a "$out/summary.txt"
done
exit "$failed"
