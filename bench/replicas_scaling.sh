#!/usr/bin/env bash
# Throughput of RecognizeScan with 1, 2 and 3 replicas on one PostgreSQL database, from
# one load client on loopback (figures in docs/BENCHMARKS.md). Starts a
# throw-away PostgreSQL server in a temporary directory (as the `postgres` user when run
# as root, like tests/testing/postgres_server.h), sets up the classes through the first
# replica, then for N = 1, 2, 3 runs silhouette-load round robin over N replicas.
# Not part of CI. Usage: bench/replicas_scaling.sh [REQUESTS] [CONCURRENCY]
set -euo pipefail
cd "$(dirname "$0")/.."
requests=${1:-300}
concurrency=${2:-4}
bin=build/bin
pgbin=$(ls -d /usr/lib/postgresql/*/bin | sort -V | tail -1)
work=$(mktemp -d /tmp/silhouette-scaling-XXXXXX)
run_pg=()
if [[ $(id -u) -eq 0 ]]; then
  chown postgres "$work"
  run_pg=(runuser -u postgres --)
fi
cleanup() {
  # start_replica runs in a command substitution (a subshell): its pids are in files.
  for f in "$work"/server*.pid; do [[ -e $f ]] && kill "$(cat "$f")" 2>/dev/null || true; done
  wait 2>/dev/null || true
  "${run_pg[@]}" "$pgbin/pg_ctl" -D "$work/data" -m fast stop >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT

pg_port=$((20000 + RANDOM % 20000))
"${run_pg[@]}" "$pgbin/initdb" -D "$work/data" -U postgres -A trust >/dev/null
"${run_pg[@]}" "$pgbin/pg_ctl" -D "$work/data" -l "$work/pg.log" -w \
  -o "-h 127.0.0.1 -p $pg_port -k $work -c fsync=off" start >/dev/null
"${run_pg[@]}" "$pgbin/createdb" -h 127.0.0.1 -p "$pg_port" -U postgres scaling
uri="postgresql://postgres@127.0.0.1:$pg_port/scaling"

start_replica() {  # $1: index; prints the port
  local log="$work/server$1.log"
  "$bin/silhouette-server" --listen 127.0.0.1:0 --store "$uri" --no-seed-class \
    --replica-id "replica-$1" --threads 2 >"$log" 2>&1 &
  echo $! >"$work/server$1.pid"
  for _ in $(seq 1 600); do
    if grep -q '"event":"serving"' "$log"; then
      grep -o '"port":[0-9]*' "$log" | head -1 | cut -d: -f2
      return
    fi
    sleep 0.1
  done
  echo "replica $1 did not start" >&2
  exit 1
}

ports=()
for i in 1 2 3; do ports+=("$(start_replica "$i")"); done
echo "PostgreSQL on $pg_port; replicas on ${ports[*]}; $(nproc) cores"
# Classes trained through replica 1; the others serve them after their next poll.
"$bin/silhouette-load" --server "127.0.0.1:${ports[0]}" --setup --requests 1 --warmup 1 >/dev/null
sleep 1
for n in 1 2 3; do
  target="ipv4:"
  for ((k = 0; k < n; ++k)); do target+="127.0.0.1:${ports[k]},"; done
  target=${target%,}
  echo "== $n replica(s): $target"
  "$bin/silhouette-load" --server "$target" --requests "$requests" --concurrency "$concurrency" \
    --warmup $((5 * n))
done
