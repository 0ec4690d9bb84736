"""The pure generation API: chunk keys and settings in, indexed chunk meshes out. No bpy."""

from __future__ import annotations

import atexit
import threading
from collections.abc import Sequence

from ..core.chunks import ChunkKey
from ..core.settings import PlanetSettings
from .generator_settings import GeneratorSettings
from .mesh import ChunkMesh
from .worker import BACKENDS, ChunkWorker

_shared: dict[tuple, ChunkWorker] = {}
_shared_lock = threading.Lock()
# What shared_worker() gives when asked for no backend or settings in particular (the add-on's
# preferences set these; VOXEL_PLANETS_BACKEND, read by the worker, overrides the backend).
_defaults: dict = {"backend": "auto", "generator": GeneratorSettings(), "cache": None}


def configure(backend: str = "auto", generator: GeneratorSettings | None = None) -> None:
    """Set the default backend (one of worker.BACKENDS: "auto", "gpu", "opengl", "wgpu", "cpu") and
    generator settings. Workers started with other defaults are stopped, so the next job starts one as
    configured."""
    generator = generator or GeneratorSettings()
    if backend not in BACKENDS:
        raise ValueError(f"backend must be one of {', '.join(BACKENDS)}, got {backend!r}")
    if (backend, generator) != (_defaults["backend"], _defaults["generator"]):
        _defaults.update(backend=backend, generator=generator)
        stop_shared_workers()


def configure_cache(cache) -> None:
    """Where every shared worker, running or started later, reads and keeps chunk meshes on disk (a
    chunk_cache.ChunkCache; None: nowhere, always generate)."""
    _defaults["cache"] = cache
    with _shared_lock:
        for worker in _shared.values():
            worker.cache = cache


def shared_cache():
    """The disk cache the shared workers use, or None."""
    return _defaults["cache"]


def shared_worker(backend: str | None = None, generator: GeneratorSettings | None = None) -> ChunkWorker:
    """A process-wide worker per (backend, generator settings), started on first use; without
    arguments, the configured ones."""
    backend = backend or _defaults["backend"]
    generator = generator or _defaults["generator"]
    with _shared_lock:
        worker = _shared.get((backend, generator))
        if worker is None or not worker.running:
            worker = ChunkWorker(backend, generator).start()
            worker.cache = _defaults["cache"]
            _shared[(backend, generator)] = worker
        return worker


def stop_shared_workers() -> None:
    with _shared_lock:
        for worker in _shared.values():
            worker.stop()
        _shared.clear()


atexit.register(stop_shared_workers)


def generate_chunks(
    keys: Sequence[ChunkKey],
    planet: PlanetSettings,
    generator: GeneratorSettings | None = None,
    backend: str | None = None,
    transitions: Sequence[int] | None = None,
) -> list[ChunkMesh]:
    """Meshes for `keys` in order, generated on the GPU (or the CPU fallback), synchronously.

    transitions: per key, the 6-bit mask of faces meeting a coarser chunk (lod.transition_masks), which
    get Transvoxel transition cells so the plan's chunks join without cracks.
    """
    return shared_worker(backend, generator).generate(list(keys), planet, transitions=transitions)


def backend_status() -> str:
    """One line for the panel: the GPU in use, or why generation fell back to the CPU."""
    with _shared_lock:
        workers = [w for w in _shared.values() if w.running]
    if not workers:
        return "Generator idle (starts on first refresh)"
    w = workers[0]
    if w.fallback_reason:
        return f"CPU fallback: {w.fallback_reason}; {w.backend_name}"  # the backend names its threads
    return f"GPU: {w.backend_name}"


def cancel_all_jobs() -> None:
    """Drop every queued job of every shared worker (file loads, unregister)."""
    with _shared_lock:
        workers = list(_shared.values())
    for worker in workers:
        worker.cancel_all()
