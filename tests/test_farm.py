"""A render farm, for real: Flamenco's Manager and two Workers (built from ../shared/flamenco/, on
loopback only) render a 12-frame fly-in of a sculpted planet with Flamenco's own job type and with
ours (farm/flamenco/scripts/voxel_planets_render.js), sharing one chunk cache beside the .blend. Every
frame's pixels equal a single-process render of it without any cache; the Workers reuse each other's
chunks; a second job generates nothing the first made; a Worker stopped mid-task and cache files
damaged on purpose change no pixel."""

from __future__ import annotations

import os
import re
import shutil
import signal
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from conftest import disk_cache_off
from helpers import ext

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
from voxel_planets.gpu.chunk_cache import entry_ok  # noqa: E402

from tools import farm_scene, flamenco  # noqa: E402

# What a farm adds (Flamenco's scheduling, the shared cache) is the same on every Blender, and each
# Blender's frames agreeing across processes is test_streaming's: the newest Blender runs it.
pytestmark = [pytest.mark.subprocess, pytest.mark.slow, pytest.mark.render, pytest.mark.once]
FRAMES = farm_scene.FRAMES


@pytest.fixture(scope="module")
def binaries():
    try:
        return flamenco.build()
    except flamenco.FlamencoMissing as exc:
        if os.environ.get("CI"):
            pytest.fail(f"the farm tests need Flamenco on CI: {exc}")
        pytest.skip(f"no Flamenco here: {exc}")


@pytest.fixture(scope="module")
def fly_in(installed, bpy_session, zips, tmp_path_factory):
    """The farm's shared storage with planet.blend (tools/farm_scene.py), and the single-process
    render of each frame without a cache: {frame: pixels}."""
    bpy = bpy_session
    root = tmp_path_factory.mktemp("farm")
    blend = root / "shared" / "planet.blend"
    blend.parent.mkdir()
    farm_scene.save_fly_in(bpy, blend)
    disk_cache_off(bpy, installed.__name__)
    assert ext(installed, "gpu.api").shared_cache() is None  # the reference: no cache at all
    bpy.context.scene.render.filepath = str(root / "reference" / "######")
    bpy.ops.render.render(animation=True)
    reference = {f: farm_scene.frame_pixels(bpy, root / "reference" / f"{f:06d}.png") for f in range(1, FRAMES + 1)}
    linux = next(z for z in zips if "linux_x64" in z.name)
    return root, blend, reference, linux


def frames_equal(bpy, out: Path, reference: dict) -> list[int]:
    """The frames whose pixels differ from the reference (none: all equal)."""
    return [f for f, want in reference.items()
            if not np.array_equal(farm_scene.frame_pixels(bpy, out / f"{f:06d}.png"), want)]


def test_a_farm_renders_the_fly_in_as_one_machine_does(binaries, fly_in, bpy_session):
    bpy = bpy_session
    root, blend, reference, linux = fly_in
    cache_dir = blend.parent / "planet_cache"
    env = {"VOXEL_PLANETS_STANDIN_ZIP": str(linux), "VOXEL_PLANETS_BACKEND": "auto"}
    with flamenco.Farm(root / "farm", binaries, flamenco.standin_command(), env) as farm:
        farm.start_manager()
        for name in ("worker-a", "worker-b"):
            farm.start_worker(name)
        farm.wait_for_workers(2)

        # Flamenco's own job type, on a cold cache: a frame a task (its default), over both Workers.
        out = root / "stock"
        job = farm.submit("simple-blender-render", "fly-in stock", farm_scene.render_settings(blend, out, 1))
        farm.wait_for_job(job)
        assert frames_equal(bpy, out, reference) == []
        counts = farm_scene.cache_counts(farm, job)
        assert len(counts) == 2, counts  # both Workers rendered
        rates = {w: read / max(read + made, 1) for w, (read, made) in counts.items()}
        print(f"farm hit rates, stock job on a cold cache: {rates}")
        assert max(rates.values()) >= 0.5  # the later Worker's frames reuse what the other made
        entries = list(cache_dir.rglob("*.chunk"))
        assert entries

        # Ours: one task fills the cache (nothing left to make), the renders read it all.
        out = root / "ours"
        settings = {**farm_scene.render_settings(blend, out, 3), "fill_cache": True}
        job = farm.submit("voxel-planets-render", "fly-in ours", settings)
        farm.wait_for_job(job)
        assert frames_equal(bpy, out, reference) == []
        tasks = farm.tasks(job)
        assert tasks and tasks[0]["name"] == "fill-chunk-cache"
        assert all(made == 0 for _, made in farm_scene.cache_counts(farm, job).values())  # the second run made nothing
        fill_log = farm.task_log(tasks[0]["id"])
        assert re.search(r"Chunk cache filled for 12 frames: [\d,]+ chunks, 0 generated", fill_log)

        # Damage two entries and stop a Worker in the middle of a task: the same frames again.
        truncated, flipped = entries[0], entries[len(entries) // 2]
        truncated.write_bytes(truncated.read_bytes()[:-9])
        data = bytearray(flipped.read_bytes())
        data[100] ^= 0x01
        flipped.write_bytes(bytes(data))
        out = root / "interrupted"
        job = farm.submit("simple-blender-render", "fly-in interrupted", farm_scene.render_settings(blend, out, 4))
        deadline = time.monotonic() + 300
        while not any(t["status"] == "active" and (t.get("worker") or {}).get("name") == "worker-a"
                      for t in farm.tasks(job)):
            assert time.monotonic() < deadline, farm.logs()
            time.sleep(0.2)
        farm.kill_worker("worker-a", signal.SIGTERM)
        farm.wait_for_job(job)
        assert frames_equal(bpy, out, reference) == []
        assert all(entry_ok(p) for p in (truncated, flipped))  # regenerated whole
        requeued = [t for t in farm.tasks(job) if (t.get("worker") or {}).get("name") == "worker-b"]
        assert len(requeued) == len(farm.tasks(job))  # worker-b finished worker-a's task too
    shutil.rmtree(root / "farm" / "manager" / "storage", ignore_errors=True)

