"""Keeps glibc from giving every multi-megabyte buffer back to the kernel.

A scan is a few MB, and each call makes fresh buffers of that size (the array's bytes,
the message, its serialisation, gRPC's copy). glibc serves blocks that large with mmap,
or trims them off the heap's top once freed, so every call touches new pages, and a
page fault costs ~10 us on a VM: +12 ms per 2 MB scan against the C++ client
(bench/python_client_overhead.py, docs/BENCHMARKS.md). With higher mmap and trim
thresholds the heap keeps those blocks and reuses them: +0.8 ms. The setting is
process-wide, so it is made once, and not where the user chose: MALLOC_MMAP_THRESHOLD_
or MALLOC_TRIM_THRESHOLD_ in the environment, or SILHOUETTE_MALLOC_DEFAULTS=1. Without
glibc it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os

_M_TRIM_THRESHOLD = -1  # glibc's malloc.h
_M_MMAP_THRESHOLD = -3
#: Blocks below this come from the heap (a 361 x 500 scan is 2 MB; glibc's own ceiling
#: for its moving threshold is 32 MB).
MMAP_THRESHOLD_BYTES = 64 << 20
#: Free memory at the heap's top kept rather than returned.
TRIM_THRESHOLD_BYTES = 256 << 20

_applied: bool | None = None


def keep_large_buffers() -> bool:
    """Raises glibc's mmap and trim thresholds, once; True when they were set."""
    global _applied
    if _applied is not None:
        return _applied
    _applied = False
    if os.environ.get("SILHOUETTE_MALLOC_DEFAULTS") == "1" or any(
            k in os.environ for k in ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_")):
        return False
    name = ctypes.util.find_library("c")
    if name is None:
        return False
    try:
        mallopt = ctypes.CDLL(name).mallopt
    except (OSError, AttributeError):  # not glibc
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    _applied = bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) and bool(
        mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))
    return _applied
