"""The heap settle (schedule/heap.py): after a long build the garbage collector's full pass runs then,
and what survives is frozen, so the full passes a frame loop triggers later scan only newer objects;
garbage cycles are still freed, frozen or not, by the next settle."""

import gc
import weakref

import pytest
from helpers import ext, make_camera, make_planet


class Node:
    def __init__(self):
        self.other = self


@pytest.fixture
def unfrozen():
    """Leave the collector as the other tests expect it: nothing frozen, collection on."""
    yield
    gc.unfreeze()
    gc.enable()


def test_settle_frees_cycles_and_freezes_the_rest(installed, unfrozen):
    heap = ext(installed, "schedule.heap")
    garbage = Node()
    gone = weakref.ref(garbage)
    del garbage  # a cycle: only the collector frees it
    kept = Node()
    assert heap.settle() > 0
    assert gone() is None and gc.get_freeze_count() > 0
    assert gc.is_tracked(kept) and not any(o is kept for o in gc.get_objects())  # frozen: not scanned

    later = weakref.ref(kept)
    del kept  # garbage now, but frozen: the collector's own passes skip it...
    gc.collect()
    assert later() is not None
    heap.settle()  # ...and the next settle frees it
    assert later() is None


def test_settle_leaves_a_disabled_collector_alone(installed, unfrozen):
    heap = ext(installed, "schedule.heap")
    gc.unfreeze()
    gc.disable()
    assert heap.settle() == 0.0 and gc.get_freeze_count() == 0 and not gc.isenabled()


def test_a_long_build_settles_the_heap_at_most_once_a_minute(scene, installed, bpy_session, unfrozen,
                                                            monkeypatch):
    bpy = bpy_session
    refresh, heap = ext(installed, "scene.refresh"), ext(installed, "schedule.heap")
    settles = []
    settle = heap.settle
    monkeypatch.setattr(heap, "settle", lambda: settles.append(settle()) or settles[-1])
    monkeypatch.setattr(heap, "SETTLE_AFTER_S", 0.0)  # every build counts as long here
    monkeypatch.setattr(heap, "_last_settle", None)
    obj = make_planet(bpy)
    cam = make_camera(bpy, (0, 0, 330))

    def build_at(location) -> int:
        cam.location = location
        bpy.context.view_layer.update()
        return refresh.refresh_planet(obj, bpy.context.scene).built

    assert build_at((0, 0, 330)) > 0 and len(settles) == 1 and gc.get_freeze_count() > 0
    assert build_at((0, 0, 330)) == 0 and len(settles) == 1  # nothing moved: no build, no settle
    assert build_at((0, 330, 0)) > 0 and len(settles) == 1  # a long build, but one settled just now
    monkeypatch.setattr(heap, "SETTLE_EVERY_S", 0.0)
    assert build_at((330, 0, 0)) > 0 and len(settles) == 2
    monkeypatch.setattr(heap, "SETTLE_AFTER_S", 60.0)
    assert build_at((0, 0, -330)) > 0 and len(settles) == 2  # a short build
