"""Helpers of the benches that measure silhouette through its public API: a
silhouette-server on a free loopback port with a throw-away store, the `silhouette`
command-line client, reading binary PCD files, and scoring detections against labelled
point boxes. Needs only Debian's python3 (no third-party modules).
"""

import array
import json
import math
import os
import platform
import socket
import subprocess
import sys
import tempfile
import time


class DataError(Exception):
    """Data is present but cannot be read as documented."""


class RunError(Exception):
    """The server or a client call failed."""


# ---------------------------------------------------------------------------------------
# Reading scans


def read_pcd_points(path):
    """The points of a PCD file, file order, as one flat array('f') of x, y, z triples;
    plus (width, height). DATA binary or binary_compressed (LZF, through Debian's
    liblzf); fields x y z as float32, other fields (rgb, ...) skipped."""
    with open(path, "rb") as f:
        blob = f.read()
    header = {}
    offset = 0
    while True:
        end = blob.find(b"\n", offset)
        if end < 0:
            raise DataError(f"{path}: PCD header has no DATA line")
        line = blob[offset:end].decode("ascii", "replace").strip()
        offset = end + 1
        if not line or line.startswith("#"):
            continue
        key, _, value = line.partition(" ")
        header[key] = value.split()
        if key == "DATA":
            break
    try:
        width, height = int(header["WIDTH"][0]), int(header["HEIGHT"][0])
        fields, sizes, types = header["FIELDS"], header["SIZE"], header["TYPE"]
        counts = header.get("COUNT", ["1"] * len(fields))
        data = header["DATA"][0]
        sizes = [int(v) for v in sizes]
        counts = [int(v) for v in counts]
    except (KeyError, IndexError, ValueError) as e:
        raise DataError(f"{path}: PCD header lacks or garbles {e}") from None
    if not len(fields) == len(sizes) == len(types) == len(counts):
        raise DataError(f"{path}: FIELDS, SIZE, TYPE and COUNT differ in length")
    if fields[:3] != ["x", "y", "z"] or sizes[:3] != [4] * 3 or types[:3] != ["F"] * 3 \
            or counts[:3] != [1] * 3 or data not in ("binary", "binary_compressed"):
        raise DataError(f"{path}: expected float32 x y z first and DATA binary or "
                        f"binary_compressed, got FIELDS {fields} SIZE {sizes} TYPE {types} "
                        f"DATA {data}")
    n = width * height
    record = sum(s * c for s, c in zip(sizes, counts))
    body = blob[offset:]
    if data == "binary_compressed":
        body = _lzf_body(path, body, record * n)
        # Field-major: every point's x, then every y, then every z (then other fields).
        xyz = array.array("f")
        xyz.frombytes(body[:12 * n])
        if sys.byteorder != "little":
            xyz.byteswap()
        points = array.array("f", bytes(12 * n))
        points[0::3] = xyz[0:n]
        points[1::3] = xyz[n:2 * n]
        points[2::3] = xyz[2 * n:3 * n]
        return points, width, height
    if len(body) != record * n:
        raise DataError(f"{path}: {len(body)} data bytes, expected {record} * {n}")
    points = array.array("f")
    if record == 12:
        points.frombytes(body)
    else:
        for i in range(n):
            points.frombytes(body[record * i:record * i + 12])
    if sys.byteorder != "little":
        points.byteswap()
    return points, width, height


def _lzf_body(path, body, expected):
    """The data of a binary_compressed PCD: uint32 compressed size, uint32 size, LZF."""
    import ctypes
    import struct
    if len(body) < 8:
        raise DataError(f"{path}: binary_compressed data shorter than its 8-byte header")
    packed, size = struct.unpack_from("<II", body, 0)
    if size != expected or packed > len(body) - 8:
        raise DataError(f"{path}: binary_compressed sizes {packed} -> {size} do not fit "
                        f"{len(body) - 8} bytes and {expected} expected")
    try:
        lzf = ctypes.CDLL("liblzf.so.1")
    except OSError as e:
        raise DataError(f"{path}: binary_compressed needs liblzf.so.1 ({e})") from None
    out = ctypes.create_string_buffer(size)
    got = lzf.lzf_decompress(body[8:8 + packed], packed, out, size)
    if got != size:
        raise DataError(f"{path}: LZF data decompresses to {got} bytes, expected {size}")
    return out.raw


def read_bin_points(path):
    """The points of a KITTI-layout .bin (float32 x y z intensity per point), file order,
    as one flat array('f') of x, y, z triples."""
    with open(path, "rb") as f:
        blob = f.read()
    if len(blob) % 16:
        raise DataError(f"{path}: {len(blob)} bytes, not a whole number of 16-byte points")
    raw = array.array("f")
    raw.frombytes(blob)
    if sys.byteorder != "little":
        raw.byteswap()
    points = array.array("f", bytes(12 * (len(raw) // 4)))
    points[0::3] = raw[0::4]
    points[1::3] = raw[1::4]
    points[2::3] = raw[2::4]
    return points


# ---------------------------------------------------------------------------------------
# Scoring helpers


def labelled_box(points, indices):
    """Axis-aligned [min, max] of the finite points at `indices`; None if none."""
    lo = [math.inf] * 3
    hi = [-math.inf] * 3
    for i in indices:
        p = points[3 * i:3 * i + 3]
        if not all(math.isfinite(v) for v in p):
            continue
        for a in range(3):
            lo[a] = min(lo[a], p[a])
            hi[a] = max(hi[a], p[a])
    if lo[0] == math.inf:
        return None
    return [lo, hi]


def inside(point, box, grow):
    """Whether `point` lies in `box` ([min, max]) grown by `grow` on every side."""
    return all(box[0][a] - grow <= point[a] <= box[1][a] + grow for a in range(3))


def auc(positives, negatives):
    """P(a person's best contour outranks another contour), ties half. A person with no
    scored contour counts as ranked below everything (None)."""
    if not positives or not negatives:
        return None
    wins = 0.0
    for p in positives:
        for n in negatives:
            if p is None:
                continue
            wins += 1.0 if p > n else 0.5 if p == n else 0.0
    return wins / (len(positives) * len(negatives))


# ---------------------------------------------------------------------------------------
# Server and client


def run_cli(client, server, args, timeout_s=600, ok_codes=(0,)):
    """(exit code, stdout, stderr) of `silhouette --server ADDR --json ARGS`."""
    cmd = [client, "--server", server, "--json", "--timeout", str(timeout_s)] + args
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout_s + 30)
    if proc.returncode not in ok_codes:
        raise RunError(f"{' '.join(cmd)}: exit {proc.returncode}: {proc.stderr.strip()}")
    return proc.returncode, proc.stdout, proc.stderr


class Server:
    """A silhouette-server on a free loopback port with its own temporary store.

    `seed_class`: the server imports its first-start class (the shipped person model, or
    the file of a --seed-class in extra_args) into the empty store.
    `class_file`: a file `silhouette class import` reads once the server serves (the
    class it holds, model included, is then in the store); None for none."""

    def __init__(self, binary, client, seed_class, workdir, extra_args=(), class_file=None):
        self.dir = tempfile.mkdtemp(prefix="server.", dir=workdir)
        self.log_path = os.path.join(self.dir, "server.log")
        sock = socket.socket()
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
        sock.close()
        self.address = f"127.0.0.1:{port}"
        cmd = [binary, "--listen", self.address, "--store", os.path.join(self.dir, "store.db"),
               "--log-level", "warn", "--store-poll-ms", "0"]
        if not seed_class:
            cmd.append("--no-seed-class")
        cmd.extend(extra_args)
        self.log = open(self.log_path, "w")
        self.proc = subprocess.Popen(cmd, stdout=self.log, stderr=subprocess.STDOUT)
        deadline = time.monotonic() + 60
        while True:
            if self.proc.poll() is not None:
                raise RunError(f"silhouette-server exited {self.proc.returncode}: "
                               f"{self.read_log()}")
            code = subprocess.run([client, "--server", self.address, "--timeout", "2", "health"],
                                  capture_output=True).returncode
            if code == 0:
                break
            if time.monotonic() > deadline:
                self.stop()
                raise RunError(f"silhouette-server not serving after 60 s: {self.read_log()}")
            time.sleep(0.2)
        self.imported = None
        if class_file is not None:
            try:
                _, out, _ = run_cli(client, self.address,
                                    ["class", "import", os.path.abspath(class_file)])
            except (RunError, subprocess.SubprocessError, OSError):
                self.stop()
                raise
            self.imported = out

    def read_log(self):
        with open(self.log_path) as f:
            return f.read()[-2000:]

    def stop(self):
        if self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=20)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        self.log.close()


def detections_of(recognize_json):
    """Detections of a `recognize --json` answer: margin (score - threshold), centroid,
    extent, points. Proto JSON leaves out zero-valued fields."""
    out = []
    for d in recognize_json.get("detections", []):
        c = d.get("centroid", {})
        e = d.get("extent", {})
        out.append({
            "class": d.get("class_name", ""),
            "margin": d.get("score", 0.0) - d.get("threshold", 0.0),
            "centroid": [c.get("x", 0.0), c.get("y", 0.0), c.get("z", 0.0)],
            "extent": [e.get("x", 0.0), e.get("y", 0.0), e.get("z", 0.0)],
            "num_points": d.get("num_points", 0),
        })
    return out


# ---------------------------------------------------------------------------------------
# Report helpers


def machine():
    """CPU model, core count and system of this host."""
    cpu = platform.processor()
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    cpu = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {"cpu": cpu, "cores": os.cpu_count(), "system": platform.platform()}


def git_commit(path):
    """Short hash of the checkout holding `path`; empty when unknown."""
    try:
        return subprocess.run(["git", "-C", path, "rev-parse", "--short", "HEAD"],
                              capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return ""


def fmt(v, digits=3):
    """A table cell: '-' for None, floats with `digits` decimals."""
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{v:.{digits}f}"
    return str(v)


def write_report(markdown_text, report, json_out):
    """The markdown on stdout; the full report as JSON in `json_out` when given."""
    sys.stdout.write(markdown_text)
    if json_out:
        with open(json_out, "w") as f:
            json.dump(report, f, indent=1)
            f.write("\n")
