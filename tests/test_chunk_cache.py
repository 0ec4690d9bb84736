"""The disk cache of chunk meshes (gpu/chunk_cache.py): what it keeps reads back exactly, the worker
reads it before generating, damaged and foreign entries are regenerated, many processes share one
folder, the least recently used entries go first, and a folder that cannot be written only slows
generation down."""

from __future__ import annotations

import dataclasses
import errno
import os
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from helpers import NOISY, surface_keys
from voxel_planets.core.edits import Edits, make_edit
from voxel_planets.gpu import ChunkWorker, GeneratorSettings, chunk_cache
from voxel_planets.gpu.chunk_cache import ChunkCache, settings_token
from voxel_planets.gpu.reference import ReferenceBackend
from voxel_planets.lod import transition_masks

ROOT = Path(__file__).resolve().parent.parent


def same_meshes(a, b) -> bool:
    """Every field of every mesh equal, arrays bit for bit."""
    if len(a) != len(b):
        return False
    for m, n in zip(a, b):
        for f in dataclasses.fields(m):
            x, y = getattr(m, f.name), getattr(n, f.name)
            if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
                if x is None or y is None or x.dtype != y.dtype or x.shape != y.shape or x.tobytes() != y.tobytes():
                    return False
            elif x != y:
                return False
    return True


@pytest.fixture(scope="module")
def made():
    """A few chunks of NOISY with transition faces, as the numpy reference makes them."""
    keys = sorted(surface_keys(NOISY, 0, 48) + surface_keys(NOISY, 1, 8))
    masks = transition_masks(keys)
    meshes = ReferenceBackend().generate(keys, NOISY, transitions=[masks[k] for k in keys])
    assert any(m.transitions for m in meshes) and sum(m.triangle_count > 0 for m in meshes) >= 6
    return keys, [masks[k] for k in keys], meshes


def test_what_is_kept_reads_back_bit_for_bit(tmp_path, made):
    keys, masks, meshes = made
    cache = ChunkCache(tmp_path)
    assert cache.read(NOISY, keys, masks, "exact") == [None] * len(keys)
    cache.write(NOISY, meshes, "exact")
    back = cache.read(NOISY, keys, masks, "exact")
    assert same_meshes(back, meshes) and cache.hits == len(keys) and cache.writes == len(keys)
    assert cache.read(NOISY, keys, masks, "wgpu") == [None] * len(keys)  # another family's are its own
    other = [(m ^ 1) for m in masks]  # another transition mask: another mesh
    assert cache.read(NOISY, keys, other, "exact") == [None] * len(keys)


def test_the_entry_name_follows_every_setting_and_each_edit():
    edited = dataclasses.replace(NOISY, edits=Edits(make_edit("ADD", (0.0, 0.0, 310.0), 12.0)))
    nudged = dataclasses.replace(NOISY, noise=dataclasses.replace(NOISY.noise, amplitude=40.000000001))
    plain_mesher = dataclasses.replace(NOISY, well_shaped_triangles=False)
    tokens = {settings_token(p) for p in (NOISY, edited, nudged, plain_mesher)}
    assert len(tokens) == 4
    assert settings_token(dataclasses.replace(NOISY)) == settings_token(NOISY)  # equal settings, one name
    cache = ChunkCache("unused")
    key = (0, 1, 2, 3)
    assert cache.entry_digest(NOISY, key, 0, "exact") != cache.entry_digest(edited, key, 0, "exact")


def test_the_worker_reads_the_cache_before_generating(tmp_path):
    """A second job for the same chunks generates none of them, and its meshes equal the generated
    ones; a job for new settings generates again."""
    keys = surface_keys(NOISY, 0, 24)
    masks = [0] * len(keys)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        plain = worker.generate(keys, NOISY)
        worker.cache = cache = ChunkCache(tmp_path)
        cold = worker.generate(keys, NOISY, transitions=masks)
        assert (cache.hits, cache.misses, cache.writes) == (0, len(keys), len(keys))
        warm = worker.generate(keys, NOISY, transitions=masks)
        assert (cache.hits, cache.misses) == (len(keys), len(keys))  # every chunk read, none generated
        worker.generate(keys[:3], dataclasses.replace(NOISY, voxel_size=4.5))
        assert (cache.hits, cache.misses, cache.writes) == (len(keys), len(keys) + 3, len(keys) + 3)
    assert same_meshes(cold, plain) and same_meshes(warm, plain)


def test_a_damaged_or_foreign_entry_is_regenerated(tmp_path, made):
    keys, masks, meshes = made
    cache = ChunkCache(tmp_path)
    cache.write(NOISY, meshes, "exact")
    paths = [cache.path_for(cache.entry_digest(NOISY, k, m, "exact")) for k, m in zip(keys, masks)]
    filled = [i for i, m in enumerate(meshes) if m.triangle_count][:4]
    truncated, flipped, foreign, empty = (paths[i] for i in filled)
    truncated.write_bytes(truncated.read_bytes()[:-7])
    data = bytearray(flipped.read_bytes())
    data[len(data) // 2] ^= 0x40
    flipped.write_bytes(bytes(data))
    data = bytearray(foreign.read_bytes())
    data[4] += 1  # another format version
    foreign.write_bytes(bytes(data))
    empty.write_bytes(b"")
    back = cache.read(NOISY, keys, masks, "exact")
    assert [i for i, m in enumerate(back) if m is None] == filled and cache.damaged == 4
    assert not any(p.exists() for p in (truncated, flipped, foreign, empty))  # removed, to be rewritten
    with ChunkWorker("cpu") as worker:
        worker.cache = cache
        again = worker.generate(keys, NOISY, transitions=masks)
    assert same_meshes(again, meshes) and all(p.exists() for p in (truncated, flipped, foreign, empty))
    assert same_meshes(cache.read(NOISY, keys, masks, "exact"), meshes)


def test_a_new_generator_version_reads_nothing_older(tmp_path, made, monkeypatch):
    keys, masks, meshes = made
    ChunkCache(tmp_path).write(NOISY, meshes, "exact")
    monkeypatch.setattr(chunk_cache, "GENERATOR_VERSION", chunk_cache.GENERATOR_VERSION + "-next")
    assert ChunkCache(tmp_path).read(NOISY, keys, masks, "exact") == [None] * len(keys)


def test_least_recently_used_entries_go_first_down_under_the_cap(tmp_path, made):
    keys, masks, meshes = made
    cache = ChunkCache(tmp_path)
    cache.write(NOISY, meshes, "exact")
    paths = [cache.path_for(cache.entry_digest(NOISY, k, m, "exact")) for k, m in zip(keys, masks)]
    now = time.time()
    for age, path in enumerate(reversed(paths)):  # the first written is the oldest
        os.utime(path, (now - 1000 - age, now - 1000 - age))
    cache.read(NOISY, keys[:1], masks[:1], "exact")  # used again: now the newest
    sizes = [p.stat().st_size for p in paths]
    total = sum(sizes)
    cache.cap_bytes = total // 2
    left = cache.trim()
    assert left <= chunk_cache.EVICT_TO * cache.cap_bytes and left == cache.size_bytes()
    kept = [p.exists() for p in paths]
    assert kept[0]  # read just now
    first_kept = kept.index(True, 1)
    assert not any(kept[1:first_kept]) and all(kept[first_kept:])  # the oldest went, in order
    assert cache.clear() == sum(kept) and cache.size_bytes() == 0


def test_writing_past_the_cap_evicts_by_itself(tmp_path, made):
    keys, masks, meshes = made
    one = len(chunk_cache.encode(meshes[-1], bytes(16)))
    cache = ChunkCache(tmp_path, cap_bytes=4 * one)
    for mesh in meshes:
        cache.write(NOISY, [mesh], "exact")
        assert cache.size_bytes() <= max(4 * one, 2 * max(len(chunk_cache.encode(m, bytes(16))) for m in meshes))
    with pytest.raises(ValueError, match="Cache Size"):
        ChunkCache(tmp_path, cap_bytes=0)


def test_a_folder_that_cannot_be_written_degrades_to_generating(tmp_path, made, monkeypatch):
    """A path under a file (unwritable whoever runs the test) and a full disk: the worker generates
    as without a cache, the cache says why once, and nothing raises."""
    keys, masks, meshes = made
    blocker = tmp_path / "not a folder"
    blocker.write_text("")
    cache = ChunkCache(blocker / "cache")
    with ChunkWorker("cpu") as worker:
        worker.cache = cache
        assert same_meshes(worker.generate(keys, NOISY, transitions=masks), meshes)
    assert cache.problem and "generating instead" in cache.problem and cache.writes == 0

    def full(path, data):
        raise OSError(errno.ENOSPC, "No space left on device")

    monkeypatch.setattr(chunk_cache, "_write_atomic", full)
    disk_full = ChunkCache(tmp_path / "full")
    disk_full.write(NOISY, meshes, "exact")
    assert "No space left on device" in disk_full.problem
    assert disk_full.read(NOISY, keys, masks, "exact") == [None] * len(keys)


_WRITER = """
import sys
sys.path[:0] = [sys.argv[1], sys.argv[1] + "/tests"]
from tools import repo_package
repo_package.load()
import hashlib
from helpers import NOISY, surface_keys
from voxel_planets.gpu.chunk_cache import ChunkCache, encode
from voxel_planets.gpu.reference import ReferenceBackend

keys = surface_keys(NOISY, 0, 6)
meshes = ReferenceBackend().generate(keys, NOISY)
want = [encode(m, bytes(16)) for m in meshes]
cache = ChunkCache(sys.argv[2])
seen = 0
for round in range(40):
    cache.write(NOISY, meshes, "exact")
    for mesh, expected in zip(cache.read(NOISY, keys, [0] * len(keys), "exact"), want):
        if mesh is not None:
            assert encode(mesh, bytes(16)) == expected, "a reader saw another mesh"
            seen += 1
assert cache.damaged == 0, f"{cache.damaged} damaged reads"
print("seen", seen)
"""


@pytest.mark.subprocess
def test_many_processes_share_one_folder(tmp_path):
    """Four processes write and read the same chunks at once: no reader ever sees a part of a file or
    another chunk's mesh, and no entry is left damaged or half-written."""
    procs = [subprocess.Popen([sys.executable, "-c", _WRITER, str(ROOT), str(tmp_path)], stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, text=True) for _ in range(4)]
    outputs = [p.communicate(timeout=300) for p in procs]
    assert all(p.returncode == 0 for p in procs), [err[-2000:] for _, err in outputs]
    assert all(out.startswith("seen ") and int(out.split()[1]) > 0 for out, _ in outputs)
    assert not list(tmp_path.rglob("*.tmp"))
    cache = ChunkCache(tmp_path)
    keys = surface_keys(NOISY, 0, 6)
    assert all(m is not None for m in cache.read(NOISY, keys, [0] * len(keys), "exact")) and cache.damaged == 0
