#!/usr/bin/env bash
# The second set-up command: install what is missing, build, and run every test. CI runs
# it as it is:
#   1. the GoogleTest suite under AddressSanitizer (LeakSanitizer on) and
#      UndefinedBehaviorSanitizer, then
#      each libFuzzer target for a bounded time (scripts/run-sanitizers.sh, clang,
#      build-sanitize/); the suite includes the PostgreSQL store and replica tests, each
#      on a throw-away PostgreSQL server;
#   2. the Kubernetes manifests' offline check (deploy/k8s/check.sh);
#   3. the container check (deploy/container-check.sh: builds the release image, runs it).
# On 2 cores a second, unsanitized run of the suite would not fit CI's 40 minutes; the
# release build is compiled inside the image in step 3. `--plain` instead builds build/
# (as scripts/run-server.sh does) and runs the suite there, unsanitized: the quick local
# loop. SILHOUETTE_SKIP_CONTAINER=1 skips step 3.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ "${1:-}" == "--plain" ]]; then
  scripts/install-deps.sh --test
  scripts/build.sh -DSILHOUETTE_WITH_ROS=ON
  ctest --test-dir build --output-on-failure --timeout 600 -j"$(nproc)"
  exit 0
fi
scripts/run-sanitizers.sh
# Kubernetes manifests (deploy/k8s/): offline schema and consistency checks, seconds.
deploy/k8s/check.sh
if [[ "${SILHOUETTE_SKIP_CONTAINER:-0}" != "1" ]]; then
  # The host side of the check uses the sanitized client built in step 1.
  ASAN_OPTIONS=detect_leaks=0 SILHOUETTE_CLIENT="$PWD/build-sanitize/bin/silhouette" \
    deploy/container-check.sh
fi
