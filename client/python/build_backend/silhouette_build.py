"""PEP 517 build backend of silhouette-client, in the source tree.

Needs nothing from a package index: it writes the wheel (a zip with the package, the
generated stubs and the .dist-info) with the standard library alone. The gRPC stubs are
generated at build time from the service's .proto files with protoc and
grpc_python_plugin (Debian 12: protobuf-compiler, protobuf-compiler-grpc; the older
python3-grpc-tools bundles a protoc that predates proto3 `optional`, which the service's
protocol uses). Generated modules live under silhouette_client._proto, their imports
rewritten to that package, so they never clash with another copy of the same protos.
"""

from __future__ import annotations

import base64
import hashlib
import io
import os
import re
import shutil
import subprocess
import tarfile
import tempfile
import tomllib
import zipfile
from pathlib import Path

HERE = Path(__file__).resolve().parent.parent  # client/python
PACKAGE = "silhouette_client"
PROTOS = ("silhouette/v1/silhouette.proto", "grpc/health/v1/health.proto")


def _project() -> dict:
    with open(HERE / "pyproject.toml", "rb") as f:
        return tomllib.load(f)["project"]


def _dist_name() -> str:
    return _project()["name"].replace("-", "_")


def _version() -> str:
    return _project()["version"]


def _proto_root() -> Path:
    """The proto/ folder: in an sdist beside pyproject.toml, in the repository two up."""
    for candidate in (HERE / "proto", HERE.parent.parent / "proto"):
        if all((candidate / p).is_file() for p in PROTOS):
            return candidate
    raise RuntimeError("silhouette .proto files not found (looked in ./proto and ../../proto)")


def generate_stubs(out_dir: Path) -> list[Path]:
    """Writes the _pb2 and _pb2_grpc modules under out_dir/silhouette_client/_proto."""
    protoc = shutil.which("protoc")
    plugin = shutil.which("grpc_python_plugin")
    if protoc is None or plugin is None:
        raise RuntimeError(
            "protoc and grpc_python_plugin are needed to build silhouette-client "
            "(Debian: apt-get install protobuf-compiler protobuf-compiler-grpc)")
    root = _proto_root()
    target = out_dir / PACKAGE / "_proto"
    target.mkdir(parents=True, exist_ok=True)
    subprocess.run(
        [protoc, f"-I{root}", f"--python_out={target}", f"--grpc_python_out={target}",
         f"--plugin=protoc-gen-grpc_python={plugin}", *PROTOS],
        check=True)
    written = []
    for path in sorted(target.rglob("*.py")):
        text = path.read_text()
        # "from silhouette.v1 import x_pb2" -> our package's copy.
        text = re.sub(r"^from (silhouette|grpc\.health)(\.\S*)? import",
                      lambda m: f"from {PACKAGE}._proto.{m.group(1)}{m.group(2) or ''} import",
                      text, flags=re.M)
        path.write_text(text)
        written.append(path)
    for folder in [target, *[p for p in target.rglob("*") if p.is_dir()]]:
        init = folder / "__init__.py"
        if not init.exists():
            init.write_text("")
            written.append(init)
    return written


def _metadata() -> str:
    p = _project()
    lines = ["Metadata-Version: 2.1", f"Name: {p['name']}", f"Version: {p['version']}",
             f"Summary: {p['description']}", f"Requires-Python: {p['requires-python']}",
             f"License: {p['license']['text']}"]
    lines += [f"Requires-Dist: {d}" for d in p.get("dependencies", [])]
    for extra, deps in p.get("optional-dependencies", {}).items():
        lines.append(f"Provides-Extra: {extra}")
        lines += [f'Requires-Dist: {d}; extra == "{extra}"' for d in deps]
    readme = (HERE / p["readme"]).read_text()
    lines += ["Description-Content-Type: text/markdown", "", readme]
    return "\n".join(lines) + "\n"


def _record_line(name: str, data: bytes) -> str:
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    return f"{name},sha256={digest},{len(data)}"


def _write_wheel(wheel_directory: str) -> str:
    name, version = _dist_name(), _version()
    wheel_name = f"{name}-{version}-py3-none-any.whl"
    dist_info = f"{name}-{version}.dist-info"
    files: dict[str, bytes] = {}
    for path in sorted((HERE / PACKAGE).rglob("*")):
        if path.is_file() and "__pycache__" not in path.parts and path.suffix in (".py", ".typed"):
            files[path.relative_to(HERE).as_posix()] = path.read_bytes()
    with tempfile.TemporaryDirectory() as tmp:
        for path in generate_stubs(Path(tmp)):
            files[path.relative_to(tmp).as_posix()] = path.read_bytes()
    files[f"{dist_info}/METADATA"] = _metadata().encode()
    files[f"{dist_info}/WHEEL"] = (
        "Wheel-Version: 1.0\nGenerator: silhouette_build\nRoot-Is-Purelib: true\n"
        "Tag: py3-none-any\n").encode()
    files[f"{dist_info}/top_level.txt"] = f"{PACKAGE}\n".encode()
    record = [_record_line(n, d) for n, d in files.items()] + [f"{dist_info}/RECORD,,"]
    files[f"{dist_info}/RECORD"] = ("\n".join(record) + "\n").encode()
    out = Path(wheel_directory) / wheel_name
    with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as whl:
        for n, d in files.items():
            info = zipfile.ZipInfo(n, date_time=(1980, 1, 1, 0, 0, 0))  # reproducible
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            whl.writestr(info, d)
    return wheel_name


# ---- PEP 517 hooks ------------------------------------------------------------------

def get_requires_for_build_wheel(config_settings=None):
    return []


def get_requires_for_build_sdist(config_settings=None):
    return []


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    return _write_wheel(wheel_directory)


def build_sdist(sdist_directory, config_settings=None):
    """The package sources with the .proto files it is generated from."""
    name = f"{_dist_name()}-{_version()}"
    out = Path(sdist_directory) / f"{name}.tar.gz"
    root = _proto_root()
    with tarfile.open(out, "w:gz") as tar:
        for rel in ("pyproject.toml", "README.md"):
            tar.add(HERE / rel, f"{name}/{rel}")
        for folder in ("build_backend", PACKAGE, "tests"):
            for path in sorted((HERE / folder).rglob("*")):
                if path.is_file() and "__pycache__" not in path.parts:
                    tar.add(path, f"{name}/{path.relative_to(HERE).as_posix()}")
        for proto in PROTOS:
            tar.add(root / proto, f"{name}/proto/{proto}")
        info = tarfile.TarInfo(f"{name}/PKG-INFO")
        data = _metadata().encode()
        info.size = len(data)
        tar.addfile(info, io.BytesIO(data))
    return out.name


if __name__ == "__main__":  # python3 build_backend/silhouette_build.py OUT_DIR: a wheel
    import sys
    print(os.path.join(sys.argv[1], build_wheel(sys.argv[1])))
