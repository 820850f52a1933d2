#!/usr/bin/env bash
# The first set-up command: install what is missing, build, and start the server on
# 127.0.0.1:50051 with its SQLite store in data/ (seeded with the shipped person model
# on first start). Extra arguments go to silhouette-server.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
mkdir -p data
exec build/bin/silhouette-server --listen 127.0.0.1:50051 --store data/silhouette.db "$@"
