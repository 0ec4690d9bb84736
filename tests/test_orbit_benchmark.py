"""The orbit benchmark (benchmarks/orbit.py) keeps its contract: a short run ends with a JSON line whose
rows carry the fields docs/performance.md reports, consistent with each other and with the frames it
timed, and writes orbit.json and the plot."""

import json
import subprocess
import sys

import pytest
from conftest import IN_REAL_BLENDER, ROOT

FRAMES = 6


@pytest.mark.subprocess
@pytest.mark.blender
@pytest.mark.skipif(IN_REAL_BLENDER, reason="starts the benchmark with this Python, which needs the bpy module")
def test_a_short_orbit_prints_its_rows_and_writes_its_files(tmp_path):
    out = tmp_path / "orbit"
    run = subprocess.run(
        [sys.executable, str(ROOT / "benchmarks" / "orbit.py"), "--frames", str(FRAMES), "--live-frames", "1",
         "--voxels", "128", "--lods", "off", "default", "--out", str(out)],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    lines = run.stdout.strip().splitlines()
    rows = json.loads(lines[-1])["rows"]
    assert [(r["voxel_size"], r["lod"]) for r in rows] == [(128, "off"), (128, "default")]
    saved = json.loads((out / "orbit.json").read_text())
    assert saved["rows"] == rows
    for r in rows:
        frames = saved["frame_ms"][f"128/{r['lod']}"]
        assert len(frames) == FRAMES
        assert r["max_ms"] == max(frames) and r["avg_ms"] == pytest.approx(sum(frames) / FRAMES)
        assert r["avg_fps"] == pytest.approx(1000 / r["avg_ms"]) and r["min_fps"] == pytest.approx(1000 / r["max_ms"])
        assert r["frames_over_33ms"] == sum(ms > 33.0 for ms in frames)
        assert r["chunks_avg"] > 0 and r["triangles_avg"] > 0 and r["objects_max"] > 0
        assert r["gc_full_passes"] >= 0 and r["gc_max_ms"] >= r["gc_full_max_ms"] >= 0.0
        parts = saved["frame_parts"][f"128/{r['lod']}"]
        assert len(parts) == FRAMES and sum(p["built"] for p in parts) == r["built"]
        assert sum(p["held"] for p in parts) == r["held"] and sum(p["recalled"] for p in parts) == r["recalled"]
        worst = r["worst_frame"]
        assert worst["ms"] == r["max_ms"] == frames[worst["frame"] - 1] and worst == {
            "frame": worst["frame"], "ms": worst["ms"], **parts[worst["frame"] - 1]}
        assert all(p["generate_ms"] >= 0 and p["write_ms"] >= 0 and p["gc_ms"] >= 0 for p in parts)
        # The generator's floor replays the camera's plan switches: some chunks exactly when the orbit
        # switched plans or held one back for its chunks.
        switched = any(p["switched"] or p["held"] for p in parts)
        assert (r["generator_floor_chunks"] > 0) == switched and (r["generator_floor_ms"] > 0) == switched
        assert all(p["generate_ms"] + p["write_ms"] + p["other_ms"] == pytest.approx(ms)
                   for p, ms in zip(parts, frames))
    assert rows[1]["rings"] > rows[0]["rings"] and rows[1]["chunks_avg"] > rows[0]["chunks_avg"]  # LOD on
    assert any(line.startswith("| 128 | default |") for line in lines)  # the table
    assert (out / "orbit.png").stat().st_size > 10_000
