#!/usr/bin/env bash
# Builds the silhouette-server image with podman and checks it from the host:
#   1. installs podman, runc and debootstrap (only what is missing);
#   2. makes the base image with debootstrap from the host's Debian mirror, once
#      (no container registry is reachable here);
#   3. builds deploy/Containerfile;
#   4. runs the image (--init, store on a fresh named volume, a free loopback port),
#      waits for grpc.health.v1 with the host's client, recognises samples/person_scene.pcd
#      and expects a "person" detection;
#   5. stops it with SIGTERM and expects exit code 0 and the server's shutdown log lines;
#   6. starts a second container on the same volume and expects the class "person" still
#      there (the store persisted).
# Containers and the volume are removed at the end; images are kept so that a re-run only
# rebuilds what changed. Run as root (podman rootful); needs build/bin/silhouette (the
# client, from scripts/build.sh). Prints PASS/FAIL per check and exits non-zero on failure.
#
# Environment: SILHOUETTE_CLIENT (the host's client, default build/bin/silhouette),
# SILHOUETTE_IMAGE (default localhost/silhouette:latest),
# SILHOUETTE_BASE_IMAGE (default localhost/silhouette-base:bookworm; pass e.g.
# debian:12-slim where a registry is reachable), SILHOUETTE_BUILD_NETWORK (force a
# podman build --network value; by default "host" is used only if the default fails),
# SILHOUETTE_HEALTH_TIMEOUT (seconds to wait for health, default 180).
set -euo pipefail
cd "$(dirname "$0")/.."
repo=$(pwd)

image=${SILHOUETTE_IMAGE:-localhost/silhouette:latest}
base_image=${SILHOUETTE_BASE_IMAGE:-localhost/silhouette-base:bookworm}
builder_image=${image%:*}-builder:latest
health_timeout=${SILHOUETTE_HEALTH_TIMEOUT:-180}
client=${SILHOUETTE_CLIENT:-$repo/build/bin/silhouette}
sample="$repo/samples/person_scene.pcd"
run_id="silhouette-check-$$"
volume="$run_id-data"

if [[ $(id -u) -ne 0 ]]; then
  if command -v sudo >/dev/null; then exec sudo --preserve-env "$0" "$@"; fi
  echo "FAIL: run as root (podman rootful, apt-get, debootstrap)" >&2
  exit 1
fi

# ---- reporting -------------------------------------------------------------------------
failures=0
timings=()
step_name=""
step_start=0
begin() {
  step_name=$1
  step_start=$(date +%s)
  echo "== $step_name"
}
end() {
  local secs=$(($(date +%s) - step_start))
  timings+=("$(printf '%5ds  %s' "$secs" "$step_name")")
}
pass() { echo "PASS: $*"; }
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
# A failure after which nothing else can be checked.
die() {
  fail "$*"
  end
  exit 1
}

work=$(mktemp -d /var/tmp/silhouette-container-check.XXXXXX)
containers=()
cleanup() {
  local rc=$?
  set +e
  for c in "${containers[@]}"; do podman rm -f -t 0 "$c" >/dev/null 2>&1; done
  podman volume rm -f "$volume" >/dev/null 2>&1
  rm -rf "$work"
  if ((${#timings[@]})); then
    echo "== durations"
    printf '%s\n' "${timings[@]}"
  fi
  if ((rc == 0 && failures == 0)); then
    echo "container check: all passed"
  else
    echo "container check: FAILED ($failures failed check(s))"
    ((rc == 0)) && rc=1
  fi
  exit "$rc"
}
trap cleanup EXIT

# ---- 1. packages -----------------------------------------------------------------------
begin "install podman runc debootstrap"
missing=()
for p in podman runc debootstrap; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  apt-get update -q
  DEBIAN_FRONTEND=noninteractive apt-get install -y -q "${missing[@]}" \
    || die "apt-get install ${missing[*]}"
fi
pass "podman $(podman --version | awk '{print $3}'), runc and debootstrap installed"
end

# runc is the runtime known to work on these machines; the ulimits keep gRPC and apt
# inside the container within what the host allows.
cat >"$work/containers.conf" <<'EOF'
[containers]
default_ulimits = ["nofile=20000:20000", "nproc=32768:32768"]

[engine]
runtime = "runc"
EOF
export CONTAINERS_CONF="$work/containers.conf"

[[ -x "$client" ]] || die "$client missing: build the client first (scripts/build.sh)"
[[ -f "$sample" ]] || die "$sample missing"

# ---- 2. base image ---------------------------------------------------------------------
# One-line apt entries for Debian's bookworm suites (main, -updates, -security) taken from
# the host's own sources, both the one-line and the deb822 format.
host_debian_sources() {
  local f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list; do
    [[ -f "$f" ]] || continue
    awk '$1 == "deb" && $0 ~ / bookworm(-updates|-security)? / {
           out = "deb"
           for (i = 2; i <= NF; i++) if ($i !~ /^\[/ && $i !~ /\]$/) out = out " " $i
           print out
         }' "$f"
  done
  for f in /etc/apt/sources.list.d/*.sources; do
    [[ -f "$f" ]] || continue
    awk 'function flush(   n, m, i, j, s, u) {
           if (types ~ /(^| )deb( |$)/ && uris != "" && suites != "" && enabled != "no") {
             n = split(suites, s, " "); m = split(uris, u, " ")
             for (j = 1; j <= m; j++)
               for (i = 1; i <= n; i++)
                 if (s[i] ~ /^bookworm(-updates|-security)?$/) print "deb " u[j] " " s[i] " " comps
           }
           types = uris = suites = comps = enabled = ""
         }
         /^[ \t]*#/ { next }
         /^[ \t]*$/ { flush(); next }
         {
           key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ +/, "")
           if (key == "types") types = $0
           else if (key == "uris") uris = $0
           else if (key == "suites") suites = $0
           else if (key == "components") comps = $0
           else if (key == "enabled") enabled = tolower($0)
         }
         END { flush() }' "$f"
  done
}

begin "base image $base_image"
if podman image exists "$base_image"; then
  pass "base image $base_image already present"
elif [[ "$base_image" != localhost/* ]]; then
  podman pull "$base_image" || die "podman pull $base_image"
  pass "pulled $base_image"
else
  host_debian_sources | awk '!seen[$0]++' >"$work/sources.list"
  mirror=$(awk '$3 == "bookworm" { print $2; exit }' "$work/sources.list")
  [[ -n "$mirror" ]] || die "no Debian bookworm mirror in the host's apt sources"
  rootfs="$work/rootfs"
  debootstrap --variant=minbase bookworm "$rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 \
    || { tail -20 "$work/debootstrap.log"; die "debootstrap --variant=minbase bookworm from $mirror"; }
  # The container's apt uses the same mirror and suites as the host, and the same
  # settings for it (a frozen snapshot mirror needs Check-Valid-Until off; a proxy).
  cp "$work/sources.list" "$rootfs/etc/apt/sources.list"
  apt-config dump | grep -E '^Acquire::(Check-Valid-Until|Check-Date|https?::Proxy) ' \
    >"$rootfs/etc/apt/apt.conf.d/90host-mirror" || true
  rm -rf "$rootfs"/var/cache/apt/archives/*.deb "$rootfs"/var/lib/apt/lists/*
  tar -C "$rootfs" --numeric-owner -cf - . \
    | podman import --change 'CMD ["/bin/bash"]' - "$base_image" >"$work/import.log" 2>&1 \
    || { cat "$work/import.log"; die "podman import of the debootstrap tree as $base_image"; }
  rm -rf "$rootfs"
  pass "base image $base_image made with debootstrap from $mirror"
fi
end

# ---- 3. image --------------------------------------------------------------------------
begin "build $image"
build_net=()
if [[ -n "${SILHOUETTE_BUILD_NETWORK:-}" ]]; then
  build_net=(--network "$SILHOUETTE_BUILD_NETWORK")
elif ! podman run --rm "$base_image" apt-get -q update >"$work/net-probe.log" 2>&1; then
  # Default (bridge) networking cannot reach the mirror: build in the host's namespace.
  if podman run --rm --network host "$base_image" apt-get -q update >>"$work/net-probe.log" 2>&1; then
    build_net=(--network host)
    echo "default container networking cannot reach the mirror; building with --network host"
  else
    tail -20 "$work/net-probe.log"
    die "apt-get update inside $base_image fails with both default and host networking"
  fi
fi
# docker format: OCI image configs have no field for the HEALTHCHECK. --jobs 2: the
# runtime stage's apt-get runs while the builder compiles.
if podman build --format docker --jobs 2 "${build_net[@]}" -f deploy/Containerfile \
  --build-arg BASE_IMAGE="$base_image" -t "$image" . >"$work/build.log" 2>&1; then
  pass "podman build -f deploy/Containerfile ($(podman image inspect -f '{{.Size}}' "$image" \
    | awk '{printf "%.0f MB", $1 / 1e6}'))"
else
  tail -40 "$work/build.log"
  die "podman build -f deploy/Containerfile"
fi
# Tag the build stage (all cached: seconds) so the layers a re-run reuses stay named, then
# drop this project's images that earlier builds left untagged (a few GB each).
podman build --format docker "${build_net[@]}" -f deploy/Containerfile --target builder \
  --build-arg BASE_IMAGE="$base_image" -t "$builder_image" . >>"$work/build.log" 2>&1 \
  || fail "tagging the build stage as $builder_image"
podman image prune -f --filter label=io.silhouette.deploy >/dev/null 2>&1 || true
end

# ---- 4. run, health, recognition -------------------------------------------------------
# start NAME: runs the image detached on $volume with a free loopback port; sets $port.
# The server admits remote calls only with bearer tokens (without --tokens-file it would
# listen on the container's loopback alone): one admin token, mounted read-only.
token="container-check-$(date +%s%N)"
printf '%s admin\n' "$token" >"$work/tokens"
chmod 0644 "$work/tokens"
start() {
  local name=$1
  containers+=("$name")
  # Without systemd podman cannot schedule the HEALTHCHECK (it says so on stderr, and
  # `podman healthcheck run` below still works): keep that noise in a file.
  podman run -d --init --name "$name" -v "$volume:/var/lib/silhouette" \
    -v "$work/tokens:/run/secrets/silhouette-tokens:ro" \
    -p 127.0.0.1::50051 "$image" --tokens-file /run/secrets/silhouette-tokens \
    >/dev/null 2>"$work/$name.run.err" \
    || { cat "$work/$name.run.err"; return 1; }
  port=$(podman port "$name" 50051/tcp | head -1 | sed 's/.*://')
  [[ -n "$port" ]]
}
# wait_healthy NAME: polls grpc.health.v1 until SERVING, the container exits or the
# timeout passes (the first start imports the shipped person model before it serves).
wait_healthy() {
  local name=$1 t0 now
  t0=$(date +%s)
  while :; do
    if "$client" --server "127.0.0.1:$port" --timeout 3 health >"$work/health.out" 2>&1; then
      echo "healthy after $(($(date +%s) - t0)) s: $(tr '\n' ' ' <"$work/health.out")"
      return 0
    fi
    if [[ "$(podman inspect -f '{{.State.Running}}' "$name")" != "true" ]]; then
      echo "container $name exited; its log:"
      podman logs "$name" 2>&1 | tail -30
      return 1
    fi
    now=$(date +%s)
    if ((now - t0 > health_timeout)); then
      echo "not healthy after $health_timeout s: $(cat "$work/health.out")"
      podman logs "$name" 2>&1 | tail -30
      return 1
    fi
    sleep 2
  done
}
# stop_cleanly NAME: SIGTERM via podman stop; expects exit 0 and the shutdown log lines.
stop_cleanly() {
  local name=$1 code
  podman stop -t 30 "$name" >/dev/null 2>>"$work/$name.run.err" || {
    cat "$work/$name.run.err"
    fail "podman stop $name"
    return
  }
  code=$(podman inspect -f '{{.State.ExitCode}}' "$name")
  if [[ "$code" == 0 ]]; then pass "$name exited with code 0 after SIGTERM"; else
    fail "$name exited with code $code after SIGTERM"
  fi
  podman logs "$name" >"$work/$name.log" 2>&1 || true
  if grep -q '"event":"shutdown"' "$work/$name.log" && grep -q '"event":"stopped"' "$work/$name.log"; then
    pass "$name logged its shutdown"
  else
    tail -20 "$work/$name.log"
    fail "$name did not log \"shutdown\" and \"stopped\""
  fi
}

begin "first start (imports the shipped person model) and health"
podman volume create "$volume" >/dev/null
start "$run_id-1" || die "podman run $image"
wait_healthy "$run_id-1" || die "health of $run_id-1 on 127.0.0.1:$port"
pass "grpc.health.v1 SERVING on 127.0.0.1:$port (published from 0.0.0.0:50051 inside)"
if [[ "$(podman exec "$run_id-1" id -u)" != 0 ]]; then
  pass "server runs as $(podman exec "$run_id-1" id -un) (uid $(podman exec "$run_id-1" id -u))"
else
  fail "server runs as root"
fi
if podman exec "$run_id-1" test -s /var/lib/silhouette/silhouette.db; then
  pass "store /var/lib/silhouette/silhouette.db written on volume $volume"
else
  fail "no store file on the volume"
fi
if podman healthcheck run "$run_id-1" >/dev/null 2>&1; then
  pass "the image's HEALTHCHECK passes"
else
  fail "podman healthcheck run $run_id-1"
fi
end

begin "recognise samples/person_scene.pcd from the host"
if "$client" --server "127.0.0.1:$port" --token "$token" --json --timeout 60 recognize "$sample" \
  >"$work/recognize.json" 2>"$work/recognize.err"; then
  if grep -Eq '"class_name": *"person"' "$work/recognize.json"; then
    pass "recognition found class person ($(grep -Ec '"class_name": *"person"' "$work/recognize.json") detection(s))"
  else
    head -c 2000 "$work/recognize.json"
    fail "no detection of class person in the recognition of $sample"
  fi
else
  cat "$work/recognize.err"
  fail "silhouette recognize $sample"
fi
code=0
"$client" --server "127.0.0.1:$port" --timeout 10 class list >"$work/anonymous.out" 2>&1 || code=$?
if [[ "$code" == 18 ]] && grep -q UNAUTHENTICATED "$work/anonymous.out"; then
  pass "a call without the bearer token is refused (UNAUTHENTICATED)"
else
  cat "$work/anonymous.out"
  fail "a call without a token got exit code $code, expected 18 (UNAUTHENTICATED)"
fi
end

# ---- 5. SIGTERM ------------------------------------------------------------------------
begin "stop with SIGTERM"
stop_cleanly "$run_id-1"
end

# ---- 6. persistence --------------------------------------------------------------------
begin "second start on the same volume"
start "$run_id-2" || die "podman run $image (second start)"
wait_healthy "$run_id-2" || die "health of $run_id-2 on 127.0.0.1:$port"
if "$client" --server "127.0.0.1:$port" --token "$token" --json class list >"$work/classes.json" 2>&1 \
  && grep -q '"person"' "$work/classes.json"; then
  pass "class person persisted on volume $volume"
else
  cat "$work/classes.json"
  fail "class person missing after restart on the same volume"
fi
stop_cleanly "$run_id-2"
end
