"""Keep the cyclic garbage collector's full passes out of a frame loop's frames. Pure Python (no bpy).

CPython runs a full collection (every tracked object) once the objects that survived the younger
collections have grown by a quarter since the last one. Blender's Python holds 70,000-90,000 such
objects, and a full pass over them stops the main thread for one or two frames of a camera animation
(docs/performance.md). So after a long build we run that pass ourselves, where it is lost in the build's
seconds, and freeze what survives (gc.freeze, which Python's documentation gives "to speed up
collection"): later full passes scan only what was made since. Each settle unfreezes first, so garbage
cycles among objects frozen by the last one are still freed, by the next long build a minute or more
later. Objects freed by reference counting (all of ours) are freed as soon as they go, frozen or not.

Whatever is frozen is unfrozen when Python exits: the interpreter's last collection never looks at
frozen objects, and the bpy module (4.5) shuts Blender down only once its own objects are freed;
without that, Blender's exit waits for ever on its audio thread.
"""

from __future__ import annotations

import atexit
import gc
import time

SETTLE_AFTER_S = 0.5  # a refresh that generated this long settles the heap (a settle costs a frame or two)
# ...unless one settled this recently: the freeze keeps full passes short for long after, and at small
# voxel sizes a camera path builds for half a second in many frames.
SETTLE_EVERY_S = 60.0
_last_settle = None  # perf_counter time of the last settle


def after_build(build_s: float) -> bool:
    """Settle after a build that took build_s seconds when it was long and no settle came within
    SETTLE_EVERY_S; returns whether it settled."""
    now = time.perf_counter()
    if build_s < SETTLE_AFTER_S or (_last_settle is not None and now - _last_settle < SETTLE_EVERY_S):
        return False
    return settle() > 0.0


def settle() -> float:
    """Collect everything, then freeze what is left; returns the seconds it took (0.0 when the
    collector is disabled: whoever disabled it chose when to collect)."""
    if not gc.isenabled():
        return 0.0
    global _last_settle
    t0 = time.perf_counter()
    gc.unfreeze()
    gc.collect()
    if _last_settle is None:
        atexit.register(gc.unfreeze)  # see the module's docstring
    gc.freeze()
    _last_settle = time.perf_counter()
    return _last_settle - t0
