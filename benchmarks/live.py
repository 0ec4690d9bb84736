"""Live mode at the timer's pace: the orbit test's planet and camera (benchmarks/orbit.py), the camera
moving one orbit frame per timer tick (live.TICK_INTERVAL_S, as an animated or scrubbed viewport
camera moves), live.step called once per tick as Blender's timer calls it. Per plan switch: the
latency until the planet shows the new plan complete; per tick: the main thread's time in live.step.
(benchmarks/orbit.py's live columns run the ticks back to back instead, with no idle time between.)
With --scrub the camera goes out for half the ticks and comes back the way it went, as a timeline
scrubbed back and forth: the way back's figures come apart, in the row's "back" entry.

Usage: .venv/bin/python benchmarks/live.py [--ticks 240] [--voxels 128 64] [--rings 8 4] [--scrub]
Last line: JSON with "rows" (one per run: switches completed, their latency, tick figures, and how long a
switch had been waiting when the run ended).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from orbit import camera_at, orbit_scene  # noqa: E402

from tools import blender_session  # noqa: E402


def run(bpy, ext, voxel: float, rings: int, ticks: int, budget_s: float | None = None,
        scrub: bool = False) -> dict:
    live = sys.modules[f"{ext.__name__}.scene.live"]
    refresh = sys.modules[f"{ext.__name__}.scene.refresh"]
    stream_mod = sys.modules[f"{ext.__name__}.schedule.stream"]
    obj, cam = orbit_scene(voxel, rings, 24)
    scene = bpy.context.scene
    refresh.refresh_planet(obj, scene)  # built once before the motion, as in the orbit test
    stream = stream_mod.existing_stream(obj.planet.uid)
    obj.planet.live = True
    made_before, swapped_before = stream.made_ahead, stream.swapped
    tick_ms, latencies, switched_at, plan = [], [], None, stream.plan
    turn = ticks // 2 if scrub else ticks  # ticks out; the rest come back
    back = {}
    next_tick = time.perf_counter()
    try:
        for tick in range(1, ticks + 1):
            if tick == turn + 1:
                back = {"latencies": len(latencies), "ticks": len(tick_ms),
                        "recalled": stream.store.recalled}
            camera_at(cam, tick if tick <= turn else 2 * turn - tick)
            bpy.context.view_layer.update()
            t0 = time.perf_counter()
            live.step(scene, bpy.context.window_manager, budget_s or live.TICK_BUDGET_S)
            tick_ms.append((time.perf_counter() - t0) * 1e3)
            if stream.plan is not plan:  # a switch (an unfinished one is superseded: counted from the first)
                plan = stream.plan
                switched_at = switched_at if switched_at is not None else t0
            if switched_at is not None and stream.complete and not stream.touched:
                latencies.append((time.perf_counter() - switched_at) * 1e3)
                switched_at = None
            next_tick += live.TICK_INTERVAL_S
            time.sleep(max(0.0, next_tick - time.perf_counter()))
        behind_ms = (time.perf_counter() - switched_at) * 1e3 if switched_at is not None else 0.0
    finally:
        obj.planet.live = False
    if back:
        way_back, back_ticks = latencies[back["latencies"]:], tick_ms[back["ticks"]:]
        back = {"switches": len(way_back), "latency_avg_ms": statistics.fmean(way_back) if way_back else 0.0,
                "latency_max_ms": max(way_back, default=0.0), "tick_avg_ms": statistics.fmean(back_ticks),
                "tick_max_ms": max(back_ticks),
                "recalled": stream.store.recalled - back["recalled"]}  # meshes shown on the way out
    return {"voxel_size": voxel, "rings": rings, "ticks": ticks, "scrub": scrub, "back": back,
            "switches": len(latencies),
            "latency_avg_ms": statistics.fmean(latencies) if latencies else 0.0,
            "latency_max_ms": max(latencies, default=0.0),
            "tick_avg_ms": statistics.fmean(tick_ms), "tick_max_ms": max(tick_ms),
            "behind_at_end_ms": behind_ms,  # a switch still not complete when the run ended, for so long
            "chunks": len(stream.chunks), "triangles": stream.triangles,
            "made_ahead": stream.made_ahead - made_before,  # chunks switches found made by the look-ahead
            "swapped": stream.swapped - swapped_before}  # region writes that swapped a staged mesh in


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ticks", type=int, default=240, help="timer ticks (orbit frames) per run")
    parser.add_argument("--voxels", type=float, nargs="+", default=[128.0, 64.0])
    parser.add_argument("--rings", type=int, nargs="+", default=[8, 4], help="8: the default")
    parser.add_argument("--budget-ms", type=float, default=None, help="main-thread budget per tick "
                        "(default: live.TICK_BUDGET_S)")
    parser.add_argument("--scrub", action="store_true", help="out for half the ticks, then back")
    args = parser.parse_args()
    ext, _ = blender_session.start(ROOT / "out" / "live-user")
    import bpy

    api = sys.modules[f"{ext.__name__}.gpu.api"]
    rows = []
    for voxel in args.voxels:
        for rings in args.rings:
            row = run(bpy, ext, voxel, rings, args.ticks, args.budget_ms and args.budget_ms / 1e3, args.scrub)
            rows.append(row)
            print(f"voxel {voxel:5g}  rings {rings}  {row['switches']:3d} switches  latency avg "
                  f"{row['latency_avg_ms']:6.0f} ms max {row['latency_max_ms']:6.0f} ms  tick avg "
                  f"{row['tick_avg_ms']:5.2f} ms max {row['tick_max_ms']:5.1f} ms  behind at the end "
                  f"{row['behind_at_end_ms']:5.0f} ms  {row['chunks']} chunks "
                  f"{row['triangles']:,} triangles", flush=True)
            if row["back"]:
                b = row["back"]
                print(f"  the way back: {b['switches']:3d} switches  latency avg {b['latency_avg_ms']:6.0f} ms max "
                      f"{b['latency_max_ms']:6.0f} ms  tick avg {b['tick_avg_ms']:5.2f} ms max "
                      f"{b['tick_max_ms']:5.1f} ms  {b['recalled']} meshes shown before", flush=True)
    print(json.dumps({"device": api.backend_status(), "rows": rows}))


if __name__ == "__main__":
    main()
