"""A frame of a frame loop (a script driving a camera along a path, a benchmark's orbit): the refresh
pipeline (refresh.show_plan) wrapped with the look-ahead. Each frame may hold a switch back while the
work it needs is not ready, shows its plan, then does its share of the work for the plans the camera
heads for: it spreads a switch's work over the frames before it, so no frame pays for a whole switch.
Not for one-off refreshes: a held switch would leave them a plan behind the camera."""

from __future__ import annotations

import time

from ..gpu.api import shared_worker
from ..schedule.stream import stream_for
from .refresh import RefreshReport, show_plan, viewer_position
from .region_staging import stage_regions

LOOKAHEAD_FILL_UNTIL_S = 0.020  # the look-ahead fills no more regions this long after a frame began
LOOKAHEAD_WAIT_UNTIL_S = 0.020  # nor waits for the last frame's job past this (Lookahead.prefetch)
# A switch waits this long at most for the look-ahead job that completes it; then it is held a frame,
# since the switch's own writes still follow (Lookahead.hold).
LOOKAHEAD_SWITCH_WAIT_S = 0.010


def refresh_frame(planet_obj, scene, progress=None, depsgraph=None) -> RefreshReport:
    """One frame's refresh of one planet, with the look-ahead (see the module's docstring)."""
    t0 = time.perf_counter()
    planet, lod = planet_obj.planet.to_settings()
    stream = stream_for(planet_obj.planet.uid)
    viewer = viewer_position(planet_obj, scene, depsgraph)
    worker = shared_worker()
    ahead = stream.lookahead
    held = ahead.hold(stream, viewer, planet, lod, worker, t0 + LOOKAHEAD_SWITCH_WAIT_S)
    plan = stream.planner.plan if held else stream.planner.update(viewer, planet, lod)
    shown_before = stream.plan
    report, motion = show_plan(planet_obj, stream, plan, planet, lod, viewer, t0, progress)
    _look_ahead(planet_obj, stream, worker, viewer, motion, planet, lod, t0, switched=stream.plan is not shown_before)
    report.held = held
    report.seconds = time.perf_counter() - t0
    return report


def _look_ahead(planet_obj, stream, worker, viewer, motion, planet, lod, t0: float, switched: bool) -> None:
    """This frame's share of the work for the plans the camera is heading for.

    The region fills go first, from the chunks at hand, while the generator still makes the last
    frame's job, so frames whose jobs run long still fill regions; then this frame's job, which runs
    on into the next frame. A frame that switched plans has paid for the switch and fills nothing."""
    ahead = stream.lookahead
    ahead.since_switch = 0 if switched else ahead.since_switch + 1
    ahead.forecast(stream, viewer, motion, planet, lod, since_switch=ahead.since_switch)
    if not switched:
        stage_regions(planet_obj, stream, t0 + LOOKAHEAD_FILL_UNTIL_S)
    ahead.prefetch(stream, worker, planet, t0 + LOOKAHEAD_WAIT_UNTIL_S)
