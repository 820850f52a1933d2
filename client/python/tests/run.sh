#!/usr/bin/env bash
# The Python client's tests as a user runs them: a fresh virtualenv on Debian's python3
# (its grpcio, protobuf, numpy, pytest, tqdm seen through --system-site-packages), the
# package installed with `pip install ./client/python` (no package index), then pytest
# against the server binaries in $1 (the build's bin/). $2: a scratch directory.
set -euo pipefail
bin_dir=$1
work=$2
here=$(cd "$(dirname "$0")/.." && pwd)
rm -rf "$work"
/usr/bin/python3 -m venv --system-site-packages "$work/venv"
"$work/venv/bin/pip" install --no-index --no-input --quiet "$here"
cd "$work"  # not the source tree: the installed package is the one imported
SILHOUETTE_BIN_DIR=$bin_dir "$work/venv/bin/python" -m pytest -q -p no:cacheprovider \
  "$here/tests"
