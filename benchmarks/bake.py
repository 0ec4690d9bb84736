"""Uniform bake cost: time and peak memory for planets of about 1M and 5M triangles (generate, weld,
write the Blender mesh), through the installed extension's planet.bake operator.

Usage: .venv/bin/python benchmarks/bake.py   (last line: JSON)
"""

from __future__ import annotations

import json
import resource
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from tools import blender_session  # noqa: E402

CASES = (("1m", 1430.0), ("5m", 3200.0))  # radius for about 1M and 5M triangles at voxel 8


def peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def main() -> None:
    ext, _ = blender_session.start(ROOT / "out" / "bake-user")
    import bpy

    api = sys.modules[f"{ext.__name__}.gpu.api"]
    result = {}
    for label, radius in CASES:
        bpy.ops.wm.read_homefile(use_empty=True)
        bpy.ops.planet.add(radius=radius, generate=False, frame_camera=False)
        planet = bpy.context.active_object
        planet.planet.voxel_size, planet.planet.amplitude, planet.planet.frequency = 8.0, 40.0, 1 / 300
        before = peak_mb()
        t0 = time.perf_counter()
        assert bpy.ops.planet.bake(source="UNIFORM", level=0) == {"FINISHED"}
        seconds = time.perf_counter() - t0
        baked = next(o for o in bpy.data.objects if o.get("voxel_planet_baked"))
        tris = len(baked.data.polygons)
        result[f"tris_{label}"] = tris
        result[f"tris_{label}_s"] = seconds
        result[f"peak_mb_{label}"] = peak_mb()
        result[f"peak_growth_mb_{label}"] = peak_mb() - before
        print(f"{label}: {tris:,} triangles baked in {seconds:.1f} s, process peak {peak_mb():,.0f} MB", flush=True)
    result["backend"] = api.backend_status()
    print(json.dumps(result))


if __name__ == "__main__":
    main()
