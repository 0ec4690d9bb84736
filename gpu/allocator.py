"""Keep freed memory for reuse in the numpy backend's process (glibc only).

The numpy backend allocates and frees arrays of a few megabytes for every group of chunks. glibc
serves blocks that large with fresh mmap pages and trims the heap top back to the system, so every
array pays the kernel's page faults again, and page faults take a process-wide lock, which also keeps
the backend's threads apart: the fallback ran at half speed (docs/performance.md, Chunks). Raising the
mmap and trim thresholds keeps such blocks in the heap for the next group. glibc raises them by itself
after freeing a larger block, so this only makes its usual state certain; other C libraries are left
alone.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3  # glibc's malloc.h
MMAP_THRESHOLD = 32 << 20  # glibc's largest dynamic mmap threshold on 64-bit
TRIM_THRESHOLD = 128 << 20  # free heap kept before returning memory to the system

_done = False


def keep_freed_memory() -> bool:
    """Set glibc's thresholds once per process; False where the C library is not glibc."""
    global _done
    if _done:
        return True
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # musl and others have no mallopt
        return False
    mallopt.argtypes, mallopt.restype = [ctypes.c_int, ctypes.c_int], ctypes.c_int
    _done = bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))
    return _done
