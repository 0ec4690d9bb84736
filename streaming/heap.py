"""Keep the cyclic garbage collector's full passes out of a frame loop's frames. Pure Python (no bpy).

CPython runs a full collection (every tracked object) once the objects that survived the younger
collections have grown by a quarter since the last one. Blender's Python holds 70,000-90,000 such
objects, and a full pass over them stops the main thread for 30-80 ms: one or two frames of a camera
animation, about once an orbit of the orbit test (benchmarks/orbit.py). So after a long build we run
that pass ourselves, where it is lost in the build's seconds, and freeze what survives (gc.freeze, which
Python's documentation gives "to speed up collection"): later full passes scan only what was made since,
5-7 ms at the orbit test's sizes. Each settle unfreezes first, so garbage cycles among objects frozen by
the last one are still freed, one build later. Objects freed by reference counting (all of ours) are
freed as soon as they go, frozen or not.
"""

from __future__ import annotations

import gc
import time

SETTLE_AFTER_S = 0.5  # a refresh that generated this long settles the heap (settle costs 30-80 ms)


def settle() -> float:
    """Collect everything, then freeze what is left; returns the seconds it took (0.0 when the
    collector is disabled: whoever disabled it chose when to collect)."""
    if not gc.isenabled():
        return 0.0
    t0 = time.perf_counter()
    gc.unfreeze()
    gc.collect()
    gc.freeze()
    return time.perf_counter() - t0
