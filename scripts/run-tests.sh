#!/usr/bin/env bash
# The second set-up command: install what is missing, build, and run every test:
# the GoogleTest suite (CTest) and the container check (deploy/container-check.sh).
# SILHOUETTE_SKIP_CONTAINER=1 skips the container check (for a quick local loop).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --test
scripts/build.sh
ctest --test-dir build --output-on-failure -j"$(nproc)"
# Kubernetes manifests (deploy/k8s/): offline schema and consistency checks, seconds.
deploy/k8s/check.sh
if [[ "${SILHOUETTE_SKIP_CONTAINER:-0}" != "1" ]]; then
  deploy/container-check.sh
fi
