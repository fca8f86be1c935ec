"""glibc's malloc thresholds for a large evaluation: freed temporaries stay mapped for the next chunk.

An evaluation allocates and frees the same few megabytes of numpy temporaries for every chunk of
rows. With its default (sliding) thresholds, glibc returns that memory to the kernel after each
chunk (it trims the heap top past 128 KiB, and serves blocks past 128 KiB with mmap) and the next
chunk faults every page in again: measured, half the time of a bake's evaluation went to those
page faults. Fixing the thresholds where glibc's own sliding rule tops out on 64-bit (32 MiB for
mmap, twice that for trimming) keeps the memory in the process between chunks; peak memory does
not grow, since freed blocks are reused.

Done once per process, for evaluations large enough to gain (the scheduler decides), on glibc
only, and never when the user set the thresholds (``MALLOC_MMAP_THRESHOLD_``,
``MALLOC_TRIM_THRESHOLD_``, ``MALLOC_TOP_PAD_``) or asked maxpath to leave the allocator alone
(``MAXPATH_MALLOC=default``). Standard library only.
"""
from __future__ import annotations

import ctypes
import os
import sys
import threading

M_TRIM_THRESHOLD = -1  # glibc's mallopt parameters (malloc.h)
M_MMAP_THRESHOLD = -3
MMAP_THRESHOLD = 32 << 20  # DEFAULT_MMAP_THRESHOLD_MAX on 64-bit glibc
TRIM_THRESHOLD = 2 * MMAP_THRESHOLD  # glibc's own rule: trim at twice the mmap threshold
USER_SETTINGS = ("MALLOC_MMAP_THRESHOLD_", "MALLOC_TRIM_THRESHOLD_", "MALLOC_TOP_PAD_")

_lock = threading.Lock()
_state = {"done": False, "tuned": False}


def keep_freed_memory() -> bool:
    """Fix glibc's thresholds for this process (once); True when they are maxpath's."""
    with _lock:
        if not _state["done"]:
            _state["done"] = True
            _state["tuned"] = _tune()
        return _state["tuned"]


def _tune() -> bool:
    if not sys.platform.startswith("linux") or os.environ.get("MAXPATH_MALLOC") == "default":
        return False
    if any(name in os.environ for name in USER_SETTINGS):
        return False
    try:
        libc = ctypes.CDLL(None)
        libc.gnu_get_libc_version  # glibc only (musl has no such function)  # noqa: B018
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD) and mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))
