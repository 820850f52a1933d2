#!/usr/bin/env bash
# Validates the Kubernetes manifests in deploy/k8s/ offline (no cluster, no API server):
#   1. deploy/k8s/check_manifests.py on each variant (replicated/, single/): the YAML,
#      every field against a schema of the Kubernetes objects used, and the consistency
#      of each variant (selectors, ports, probes, Secrets/claims referenced, resources,
#      security settings, PodDisruptionBudget) and of the server's flags with
#      server/main.cc;
#   2. deploy/k8s/check_manifests_test.py: the check itself, which must fail on each of a
#      list of deliberately broken copies of the manifests (made in a temporary directory).
# kubectl is not used: `kubectl apply --dry-run=client` asks an API server for its
# resource list even with --validate=false, so it cannot run here (deploy/README.md).
# Installs python3 and python3-yaml if missing (apt-get; sudo when not root). Runs in
# about a second once they are installed; scripts/run-tests.sh runs it after the unit
# tests. Prints PASS/FAIL and exits non-zero on any problem.
set -euo pipefail
cd "$(dirname "$0")/../.."
start=$(date +%s%N)

packages=(python3 python3-yaml)
SUDO=""
if [[ $(id -u) -ne 0 ]]; then SUDO="sudo"; fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q --no-install-recommends "${missing[@]}"
fi
# Debian's interpreter, the one python3-yaml is installed for (a python3 earlier on PATH,
# e.g. a pyenv shim, may lack the yaml module). -B: no __pycache__ in the work tree.
py=/usr/bin/python3

failures=0
echo "== deploy/k8s manifests"
if "$py" -B deploy/k8s/check_manifests.py deploy/k8s/replicated deploy/k8s/single; then
  echo "PASS: manifests of deploy/k8s/replicated and deploy/k8s/single"
else
  echo "FAIL: manifests (problems above)"
  failures=$((failures + 1))
fi
echo "== the check refuses broken manifests"
out=$(mktemp)
trap 'rm -f "$out"' EXIT
if "$py" -B deploy/k8s/check_manifests_test.py >"$out" 2>&1; then
  ran=$(grep -E '^Ran [0-9]+ tests' "$out" || true)
  echo "PASS: check_manifests_test.py: $ran; every broken copy refused"
else
  cat "$out"
  echo "FAIL: check_manifests_test.py (output above)"
  failures=$((failures + 1))
fi
echo "k8s check: $(((($(date +%s%N) - start) / 1000000))) ms"
if ((failures)); then
  echo "k8s check: FAILED ($failures)"
  exit 1
fi
echo "k8s check: all passed"
