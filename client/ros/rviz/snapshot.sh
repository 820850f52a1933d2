#!/usr/bin/env bash
# Screenshot of RViz showing silhouette_node at work: a throw-away roscore, a server on a
# fresh store (it imports the shipped person model), silhouette_node in /demo, the
# sample scan published on /demo/cloud at 2 Hz, and RViz with silhouette.rviz under Xvfb.
#
#   client/ros/rviz/snapshot.sh [OUT.png]     (default docs/images/rviz_detections.png)
#
# Needs a built tree (build/bin, or $SILHOUETTE_BIN) and Debian's rviz, xvfb,
# imagemagick, python3-rospy and python3-sensor-msgs. SNAPSHOT_WAIT_S (default 15) is how
# long RViz runs before the capture. Everything it starts is stopped on exit; its logs
# are kept only when it fails.
set -euo pipefail

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../../.." && pwd)
bin=${SILHOUETTE_BIN:-$root/build/bin}
out=${1:-$root/docs/images/rviz_detections.png}
wait_s=${SNAPSHOT_WAIT_S:-15}
py=/usr/bin/python3   # Debian's, with rospy (a pyenv python3 on PATH has no ROS modules)

for tool in roscore rviz xvfb-run import /usr/bin/convert "$bin/silhouette-server" \
  "$bin/silhouette_node"; do
  command -v "$tool" >/dev/null || { echo "snapshot.sh: $tool not found" >&2; exit 1; }
done

work=$(mktemp -d /tmp/silhouette_rviz.XXXXXX)
pids=()
ok=0
cleanup() {
  # Newest first: publisher, node, server, roscore (SIGINT is their clean shutdown).
  for ((i = ${#pids[@]} - 1; i >= 0; i--)); do
    kill -INT "${pids[i]}" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "${pids[i]}" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "${pids[i]}" 2>/dev/null || true
    wait "${pids[i]}" 2>/dev/null || true
  done
  if [[ $ok == 1 ]]; then rm -rf "$work"; else echo "snapshot.sh: logs in $work" >&2; fi
}
trap cleanup EXIT

free_port() {
  "$py" -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}
# wait_for SECONDS WHAT COMMAND...: runs COMMAND until it succeeds.
wait_for() {
  local seconds=$1 what=$2
  shift 2
  for _ in $(seq $((seconds * 5))); do "$@" >/dev/null 2>&1 && return 0; sleep 0.2; done
  echo "snapshot.sh: no $what after ${seconds}s" >&2
  return 1
}

ros_port=$(free_port)
export ROS_MASTER_URI=http://127.0.0.1:$ros_port ROS_HOME=$work ROS_LOG_DIR=$work/log
export ROS_IP=127.0.0.1
unset ROS_HOSTNAME
start=$SECONDS

roscore -p "$ros_port" >"$work/roscore.log" 2>&1 &
pids+=($!)
"$bin/silhouette-server" --listen 127.0.0.1:0 --store "$work/store.db" >"$work/server.log" 2>&1 &
pids+=($!)
wait_for 60 "roscore" "$py" -c 'import rosgraph, sys; sys.exit(not rosgraph.is_master_online())'
wait_for 60 "serving server" grep -q '"event":"serving"' "$work/server.log"
server_port=$(grep -o '"event":"serving".*' "$work/server.log" | grep -o '"port":[0-9]*' |
  head -n 1 | cut -d: -f2)

"$bin/silhouette_node" __ns:=/demo _server:=127.0.0.1:"$server_port" _queue_size:=1 \
  >"$work/node.log" 2>&1 &
pids+=($!)
"$py" "$here/publish_pcd.py" "$root/samples/person_scene.pcd" /demo/cloud laser 2 \
  >"$work/publisher.log" 2>&1 &
pids+=($!)

# Until the node has sent markers for a detection: a MarkerArray whose array (its first
# 4 bytes count it) holds more than the DELETEALL.
"$py" - <<'EOF' || { echo "snapshot.sh: no detection markers on /demo/markers" >&2; exit 1; }
import struct, sys, threading
import rospy
got = threading.Event()
def seen(msg):
    if struct.unpack_from("<I", msg._buff)[0] > 1:
        got.set()
rospy.init_node("snapshot_wait", anonymous=True, disable_signals=True)
rospy.Subscriber("/demo/markers", rospy.AnyMsg, seen)
sys.exit(0 if got.wait(60) else 1)
EOF
echo "snapshot.sh: detections after $((SECONDS - start))s; RViz for ${wait_s}s" >&2

shot=$work/screen.png
# shellcheck disable=SC2016  # $1..$4 are bash -c's arguments, expanded there
xvfb-run -a -s "-screen 0 1280x800x24" bash -c '
  rviz -d "$1" >"$2/rviz.log" 2>&1 &
  rviz=$!
  sleep "$3"
  import -window root "$4"
  kill -INT $rviz
  wait $rviz || true' rviz "$here/silhouette.rviz" "$work" "$wait_s" "$shot"

mkdir -p "$(dirname "$out")"
# 256 colours keep the PNG small; the view is points on a flat background.
/usr/bin/convert "$shot" -strip -dither None -colors 256 PNG8:"$out"
ok=1
echo "snapshot.sh: wrote $out ($(stat -c %s "$out") bytes) in $((SECONDS - start))s" >&2
