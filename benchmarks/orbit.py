"""The orbit test: planet radius 50,000, 7 octaves, one seed; the camera 5,000 above the surface orbits
once in 600 frames facing the centre; voxel sizes 8 to 128, each with LOD off (one level) and on (4, 2
and 1 rings, and the default).

Per frame, synchronous mode: plan + generate + stream time (with the look-ahead, the default, which
generates the chunks and fills the region meshes of the plans the camera is heading for;
--no-lookahead for without). Live mode: main-thread time per tick and the latency until the frame's
plan is complete. The planet is built once before the orbit starts (this measures a moving viewer,
not loading), and that first build is reported apart.

Usage: .venv/bin/python benchmarks/orbit.py [--frames 600] [--live-frames 60] [--voxels 8 16 32 64 128]
       [--lods off 'rings 4' ...] [--no-lookahead] [--out NAME]
Each row also gives the generator's floor: the chunks the orbit's plan switches make (the chunks
each adds, and the kept ones whose transition faces change), generated back to back on a generator
of their own, without Blender, divided by the frames. No frame loop on this machine can average less.

Writes out/orbit/orbit.json (rows, per-frame times, and per frame what it spent them on) and
out/orbit/orbit.png; last line: JSON with "rows" (each with its worst frame's parts).
"""

from __future__ import annotations

import argparse
import gc
import json
import math
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402

OUT = ROOT / "out" / "orbit"
RADIUS, ALTITUDE, ORBIT_FRAMES = 50_000.0, 5_000.0, 600
LOD_CONFIGS = (("off", 1, 4), ("rings 4", 24, 4), ("rings 2", 24, 2), ("rings 1", 24, 1), ("default", 24, None))


def camera_at(cam, frame: int) -> None:
    from mathutils import Vector

    angle = 2 * math.pi * frame / ORBIT_FRAMES
    r = RADIUS + ALTITUDE
    cam.location = (r * math.cos(angle), r * math.sin(angle), 0.0)
    cam.rotation_euler = (-Vector(cam.location)).to_track_quat("-Z", "Y").to_euler()


pauses: list[tuple[int, float]] = []  # (generation, ms) of each cycle-collector pass while timing frames
_pass_started = [0.0]


def time_collections(phase: str, info: dict) -> None:
    """gc.callbacks hook: record how long each collection pass stops the frame loop."""
    if phase == "start":
        _pass_started[0] = time.perf_counter()
    else:
        pauses.append((info["generation"], (time.perf_counter() - _pass_started[0]) * 1e3))


def orbit_scene(voxel: float, rings: int, max_levels: int, transition_cells: bool = True):
    """A new empty scene with the orbit test's planet (not generated yet) and its camera at frame 0."""
    import bpy

    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    cam = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    scene.collection.objects.link(cam)
    scene.camera = cam
    bpy.ops.planet.add(radius=RADIUS, generate=False, frame_camera=False)
    obj = bpy.context.active_object
    p = obj.planet
    p.voxel_size, p.seed, p.octaves, p.frequency = voxel, 1234, 7, 1 / 4000
    p.amplitude, p.min_height, p.rings, p.max_levels = 1500.0, 0.2, rings, max_levels
    p.transition_cells = transition_cells
    camera_at(cam, 0)
    bpy.context.view_layer.update()
    return obj, cam


def parse_args():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=ORBIT_FRAMES, help="frames of the orbit to run")
    parser.add_argument("--live-frames", type=int, default=60, help="frames also run in live mode")
    parser.add_argument("--voxels", type=float, nargs="+", default=[8, 16, 32, 64, 128])
    parser.add_argument("--lods", nargs="+", default=[c[0] for c in LOD_CONFIGS],
                        help="LOD configurations to run (off, 'rings 4', 'rings 2', 'rings 1', default)")
    parser.add_argument("--no-transition-cells", action="store_true", help="plain chunks, cracks and all")
    parser.add_argument("--no-lookahead", dest="lookahead", action="store_false",
                        help="synchronous refreshes without the look-ahead (schedule/lookahead.py)")
    parser.add_argument("--replot", action="store_true", help="redraw out/orbit/orbit.png from orbit.json")
    parser.add_argument("--out", default="orbit", help="output folder under out/ (orbit.json, orbit.png)")
    return parser.parse_args()


def main() -> None:
    args = parse_args()
    global OUT
    OUT = ROOT / "out" / args.out
    if args.replot:
        saved = json.loads((OUT / "orbit.json").read_text())
        plot(saved["frame_ms"], OUT / "orbit.png", saved["device"])
        return
    ext, _ = blender_session.start(ROOT / "out" / "orbit-user")
    import importlib

    import bpy

    modules = {name: importlib.import_module(f"{ext.__name__}.{name}")
               for name in ("scene.refresh", "scene.frame_loop", "scene.live", "schedule.stream", "gpu.api",
                            "gpu.worker", "lod")}
    default_rings = bpy.types.Object.bl_rna.properties["planet"].fixed_type.properties["rings"].default
    rows, traces, frame_parts = [], {}, {}
    for voxel in args.voxels:
        for name, max_levels, rings in LOD_CONFIGS:
            if name not in args.lods:
                continue
            rings = rings or default_rings
            obj, cam = orbit_scene(voxel, rings, max_levels, not args.no_transition_cells)
            t0 = time.perf_counter()
            modules["scene.refresh"].refresh_planet(obj, bpy.context.scene)
            initial_ms = (time.perf_counter() - t0) * 1e3
            orbit = run_orbit(bpy, modules, obj, cam, args.frames, args.lookahead)
            tick_ms, latency_ms = run_live(bpy, modules, obj, cam, args.frames, args.live_frames)
            row = make_row(voxel, name, rings, max_levels, initial_ms, orbit, tick_ms, latency_ms, args)
            row.update(generator_floor(modules, obj, args.frames))
            rows.append(row)
            traces[f"{voxel:g}/{name}"] = orbit["frame_ms"]
            frame_parts[f"{voxel:g}/{name}"] = orbit["parts"]
            print_row(row)
    device = modules["gpu.api"].backend_status()
    OUT.mkdir(parents=True, exist_ok=True)
    (OUT / "orbit.json").write_text(json.dumps({"device": device, "rows": rows, "frame_ms": traces,
                                                "frame_parts": frame_parts}, indent=1))
    plot(traces, OUT / "orbit.png", device)
    print_table(rows, device)
    print(json.dumps({"device": device, "frames": args.frames, "live_frames": args.live_frames, "rows": rows}))


def run_orbit(bpy, modules, obj, cam, frames: int, lookahead: bool) -> dict:
    """The synchronous orbit: per frame its time and what it spent it on (a worst frame can be told
    apart afterwards), and the totals over the orbit."""
    refresh, frame_loop, stream_mod = modules["scene.refresh"], modules["scene.frame_loop"], modules["schedule.stream"]
    scene, p = bpy.context.scene, obj.planet
    out = {"frame_ms": [], "parts": [], "chunks": [], "triangles": [], "objects": [],
           "built": 0, "prefetched": 0, "recalled": 0, "held": 0}
    pauses.clear()
    gc.callbacks.append(time_collections)
    for frame in range(1, frames + 1):
        camera_at(cam, frame)
        bpy.context.view_layer.update()
        shown, collected = stream_mod.existing_stream(p.uid).plan, len(pauses)
        t0 = time.perf_counter()
        report = (frame_loop.refresh_frame if lookahead else refresh.refresh_planet)(obj, scene)
        ms = (time.perf_counter() - t0) * 1e3
        out["frame_ms"].append(ms)
        generate_ms, write_ms = report.generate_s * 1e3, report.write_s * 1e3
        out["parts"].append({
            "generate_ms": generate_ms,  # waiting for chunks the switch needed now
            "write_ms": write_ms,  # region meshes written (or swapped in) for the shown plan
            "other_ms": ms - generate_ms - write_ms,  # planning, look-ahead, staging
            "gc_ms": sum(pause for _, pause in pauses[collected:]),
            "switched": stream_mod.existing_stream(p.uid).plan is not shown,
            "built": report.built, "prefetched": report.prefetched, "recalled": report.recalled,
            "held": report.held,
        })
        out["chunks"].append(report.chunks)
        out["triangles"].append(report.triangles)
        out["objects"].append(report.objects)
        out["built"] += report.built
        out["prefetched"] += report.prefetched
        out["recalled"] += report.recalled
        out["held"] += report.held
    gc.callbacks.remove(time_collections)
    out["pauses"] = list(pauses)
    return out


def generator_floor(modules, obj, frames: int) -> dict:
    """The chunks the orbit's switches make, generated back to back on a new generator (an empty
    density cache, like the orbit's at its first build): the time it takes over the frames is the
    least a frame can average here. A chunk made before with the same transition faces, or found
    empty, is not made again (the stream keeps recent meshes, within bounds); the first plan is left
    out, as the orbit leaves out the first build."""
    lod_mod = modules["lod"]
    planet, lod = obj.planet.to_settings()
    planner, shown, masks, switches = lod_mod.Planner(), frozenset(), {}, []
    for frame in range(frames + 1):
        angle, r = 2 * math.pi * frame / ORBIT_FRAMES, RADIUS + ALTITUDE
        plan = planner.update((r * math.cos(angle), r * math.sin(angle), 0.0), planet, lod)
        if plan is shown:
            continue
        new_masks = lod_mod.transition_masks(plan) if lod.transition_cells else dict.fromkeys(plan, 0)
        kept = sorted(k for k in plan & shown if new_masks[k] != masks[k])
        switches.append([(k, new_masks[k]) for k in sorted(plan - shown) + kept])
        shown, masks = plan, new_masks
    worker, empty, made, seconds, chunks = modules["gpu.worker"].ChunkWorker().start(), set(), set(), 0.0, 0
    try:
        for index, items in enumerate(switches):
            items = [item for item in items if item[0] not in empty and item not in made]
            made.update(items)
            t0 = time.perf_counter()
            job = worker.submit([k for k, _ in items], planet, transitions=[mask for _, mask in items])
            meshes = job.collect()
            if index:
                seconds += time.perf_counter() - t0
                chunks += len(items)
            empty.update(m.key for m in meshes if not m.triangle_count)
    finally:
        worker.stop()
    return {"generator_floor_ms": seconds * 1e3 / frames, "generator_floor_chunks": chunks}


def run_live(bpy, modules, obj, cam, first: int, frames: int) -> tuple[list, list]:
    """Live mode on for `frames` more frames: (main-thread time per tick, latency per frame until the
    frame's plan is complete)."""
    live, stream_mod = modules["scene.live"], modules["schedule.stream"]
    tick_ms, latency_ms = [], []
    obj.planet.live = True
    for frame in range(first + 1, first + 1 + frames):
        camera_at(cam, frame)
        bpy.context.view_layer.update()
        start = time.perf_counter()
        while True:
            t0 = time.perf_counter()
            live.step(bpy.context.scene, bpy.context.window_manager)
            tick_ms.append((time.perf_counter() - t0) * 1e3)
            stream = stream_mod.existing_stream(obj.planet.uid)
            if stream.complete and not stream.touched:
                break
            time.sleep(0.001)
        latency_ms.append((time.perf_counter() - start) * 1e3)
    obj.planet.live = False
    return tick_ms, latency_ms


def make_row(voxel, name, rings, max_levels, initial_ms, orbit, tick_ms, latency_ms, args) -> dict:
    frame_ms, pauses_seen = orbit["frame_ms"], orbit["pauses"]
    full_ms = [ms for generation, ms in pauses_seen if generation == 2]
    avg = statistics.fmean(frame_ms)
    worst = max(range(len(frame_ms)), key=frame_ms.__getitem__)
    return {
        "voxel_size": voxel, "lod": name, "rings": rings, "max_levels": max_levels,
        "avg_ms": avg, "max_ms": max(frame_ms), "min_ms": min(frame_ms),
        "p99_ms": sorted(frame_ms)[int(0.99 * (len(frame_ms) - 1))],
        "frames_over_33ms": sum(ms > 33.0 for ms in frame_ms),
        # Python's cycle collector during the frames: full passes (and the longest), and the
        # longest pass of any generation (schedule/heap.py keeps full passes short)
        "gc_full_passes": len(full_ms), "gc_full_max_ms": max(full_ms, default=0.0),
        "gc_max_ms": max((ms for _, ms in pauses_seen), default=0.0),
        "avg_fps": 1000 / avg if avg else float("inf"),
        "min_fps": 1000 / max(frame_ms) if max(frame_ms) else float("inf"),
        "max_fps": 1000 / min(frame_ms) if min(frame_ms) else float("inf"),
        "initial_ms": initial_ms,
        "live_tick_avg_ms": statistics.fmean(tick_ms) if tick_ms else 0.0,
        "live_tick_max_ms": max(tick_ms, default=0.0),
        "live_latency_avg_ms": statistics.fmean(latency_ms) if latency_ms else 0.0,
        "live_latency_max_ms": max(latency_ms, default=0.0),
        "chunks_avg": statistics.fmean(orbit["chunks"]), "triangles_avg": statistics.fmean(orbit["triangles"]),
        "objects_max": max(orbit["objects"]), "built": orbit["built"], "prefetched": orbit["prefetched"],
        "recalled": orbit["recalled"],
        "held": orbit["held"], "lookahead": args.lookahead, "transition_cells": not args.no_transition_cells,
        "worst_frame": {"frame": worst + 1, "ms": frame_ms[worst], **orbit["parts"][worst]},
    }


def print_row(row) -> None:
    w = row["worst_frame"]
    print(f"voxel {row['voxel_size']:>5g}  LOD {row['lod']:<8}  avg {row['avg_ms']:7.2f} ms  "
          f"max {row['max_ms']:7.1f} ms  "
          f"min fps {row['min_fps']:7.1f}  avg fps {row['avg_fps']:7.1f}  "
          f"{row['frames_over_33ms']:3d} over 33 ms  gc {row['gc_max_ms']:4.1f} ms  "
          f"tick {row['live_tick_avg_ms']:5.2f}"
          f"/{row['live_tick_max_ms']:5.1f} ms  latency {row['live_latency_avg_ms']:6.1f} ms  "
          f"{row['chunks_avg']:7.0f} chunks {row['triangles_avg']:9.0f} tris {row['objects_max']:4d} obj  "
          f"{row['prefetched']}/{row['built']} built ahead, {row['recalled']} shown before, "
          f"{row['held']} frames held; "
          f"generator floor {row['generator_floor_ms']:.1f} ms ({row['generator_floor_chunks']} chunks); "
          f"worst frame {w['frame']}: "
          f"wait {w['generate_ms']:.1f}, write {w['write_ms']:.1f}, other {w['other_ms']:.1f}, "
          f"gc {w['gc_ms']:.1f} ms{', a switch' if w['switched'] else ''}{', held' if w['held'] else ''}",
          flush=True)


def print_table(rows, device) -> None:
    print(f"\n| voxel | LOD | min fps | avg fps | max fps | avg ms | max ms | frames > 33 ms | "
          f"live tick avg / max ms | live latency avg / max ms | chunks | triangles |   ({device})")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        print(f"| {r['voxel_size']:g} | {r['lod']} | {r['min_fps']:.1f} | {r['avg_fps']:.1f} | {r['max_fps']:.0f} | "
              f"{r['avg_ms']:.2f} | {r['max_ms']:.1f} | {r['frames_over_33ms']} | "
              f"{r['live_tick_avg_ms']:.2f} / {r['live_tick_max_ms']:.1f} | "
              f"{r['live_latency_avg_ms']:.0f} / {r['live_latency_max_ms']:.0f} | {r['chunks_avg']:.0f} | "
              f"{r['triangles_avg']:,.0f} |")


def plot(traces, path: Path, device: str) -> None:
    """Frame time over the orbit for the coarsest voxel size, LOD off against on (LOD's effect)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    voxel = max(float(label.split("/")[0]) for label in traces)
    fig, ax = plt.subplots(figsize=(9, 4.2), dpi=110)
    for label, ms in traces.items():
        v, lod = label.split("/")
        if float(v) == voxel:
            ax.plot(range(1, len(ms) + 1), ms, lw=0.8, label=f"LOD {lod}")
    ax.axhline(1000 / 60, color="k", ls="--", lw=0.8, label="16.7 ms (60 fps)")
    ax.axhline(33.0, color="k", ls=":", lw=0.8, label="33 ms (worst-frame target)")
    ax.set_yscale("log")
    ax.set_xlabel("frame of the orbit (600 = one orbit)")
    ax.set_ylabel("plan + generate + stream (ms)")
    ax.set_title(f"Orbit test, voxel size {voxel:g}, synchronous refresh every frame ({device})", fontsize=9)
    ax.legend(fontsize=7, ncol=4, loc="upper center")
    fig.tight_layout()
    fig.savefig(path)


if __name__ == "__main__":
    main()
