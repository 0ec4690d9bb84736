"""One thread owns the GPU context; jobs go in through a queue and each job's batches of chunk meshes
come out through its own handle (jobs.py).

Blender's main thread must never make a GL context current (after a render Blender's own EGL context
stays current there), so every moderngl (and wgpu) call happens on this worker. "auto" takes OpenGL 4.3
compute where it exists, else WebGPU through wgpu (Metal on macOS, Vulkan or D3D12 elsewhere), else the
numpy reference on every core, and says why in `fallback_reason`.
"""

from __future__ import annotations

import itertools
import os
import queue
import sys
import threading
import time
import traceback
from collections.abc import Callable, Sequence
from contextlib import contextmanager

from ..core.chunks import ChunkKey, is_chunk_key
from ..core.settings import PlanetSettings
from .generator_settings import GeneratorSettings
from .jobs import BatchResult, Job, JobHandle
from .mesh import ChunkMesh
from .reference import ReferenceBackend, check_transitions

# auto: the first that starts of OpenGL, wgpu, CPU; gpu: of OpenGL and wgpu, else an error; opengl, wgpu,
# cpu: that one only.
BACKENDS = ("auto", "gpu", "opengl", "wgpu", "cpu")
_STOP = object()


def _validate_keys(keys: Sequence[ChunkKey]) -> list[ChunkKey]:
    out = []
    for k in keys:
        if not is_chunk_key(k):
            raise ValueError(f"chunk keys must be (level, x, y, z) tuples of ints with level 0..30, got {k!r}")
        out.append(k)
    return out


# The generator thread's nice value on Linux: a background build's, so the scheduler gives Blender's
# main thread (the interface, region writes) a core before it and before the threads it starts (Mesa's
# llvmpipe runs twice as many threads as cores), and a live tick is not preempted mid-write.
GENERATOR_NICE = 10
# The longest the generator thread waits for a main-thread tick to end (main_thread_busy): a tick held
# up (in a debugger, say) slows generation but never stops it.
MAX_TURN_WAIT_S = 0.05


def _lower_priority() -> None:
    """Lower the calling thread's priority to GENERATOR_NICE. Linux only: there nice is per thread
    (setpriority on a thread id), elsewhere it would lower the whole of Blender."""
    if not sys.platform.startswith("linux"):
        return
    try:
        tid = threading.get_native_id()
        os.setpriority(os.PRIO_PROCESS, tid, max(os.getpriority(os.PRIO_PROCESS, tid), GENERATOR_NICE))
    except OSError:  # a sandbox that forbids it: the thread runs as it is
        pass


class ChunkWorker:
    def __init__(self, backend: str = "auto", generator: GeneratorSettings | None = None, gl_options=None):
        if backend not in BACKENDS:
            raise ValueError(f"backend must be one of {BACKENDS}, got {backend!r}")
        self.requested = os.environ.get("VOXEL_PLANETS_BACKEND", backend)
        if self.requested not in BACKENDS:
            raise ValueError(f"VOXEL_PLANETS_BACKEND must be one of {BACKENDS}, got {self.requested!r}")
        self.generator = generator or GeneratorSettings()
        self._gl_options = gl_options or {}
        self._jobs: queue.Queue = queue.Queue()
        self._running: Job | None = None  # the job the generator thread works on now
        # Meshes made before, on disk (chunk_cache.ChunkCache), read before generating and written after;
        # the Blender glue sets it from the preferences and the scene. None: always generate.
        self.cache = None
        self.cache_family = "exact"
        self._ids = itertools.count(1)
        self._ready = threading.Event()
        self._main_idle = threading.Event()  # cleared while the main thread works a timed tick
        self._main_idle.set()
        self._thread: threading.Thread | None = None
        self.backend_name = "not started"
        self.fallback_reason: str | None = None
        self.start_error: str | None = None
        self.last_stats = None

    # -- lifecycle -------------------------------------------------------------------------------
    def start(self, timeout: float = 60.0) -> ChunkWorker:
        if self.running:
            return self
        self._ready.clear()
        self._thread = threading.Thread(target=self._run, name="voxel-planets-gpu", daemon=True)
        self._thread.start()
        if not self._ready.wait(timeout):
            raise RuntimeError("the generator thread did not start in time")
        if self.start_error:
            self._thread.join()
            self._thread = None
            raise RuntimeError(self.start_error)
        return self

    def stop(self, timeout: float = 30.0) -> None:
        """Stops after the batch in progress; pending jobs are dropped; GL objects are released."""
        thread = self._thread
        if thread is None:
            return
        self.cancel_all()
        self._jobs.put(_STOP)
        thread.join(timeout)
        if thread.is_alive():
            raise RuntimeError("the generator thread did not stop in time")
        self._thread = None

    @property
    def running(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    def __enter__(self) -> ChunkWorker:
        return self.start()

    def __exit__(self, *exc) -> None:
        self.stop()

    @contextmanager
    def main_thread_busy(self):
        """Around a timed main-thread step (a live tick): meanwhile the generator thread keeps the GPU
        running but waits before its own Python steps (at most MAX_TURN_WAIT_S), so the two threads do
        not trade the GIL, which costs the main thread up to a switch interval (5 ms) per numpy call."""
        self._main_idle.clear()
        try:
            yield
        finally:
            self._main_idle.set()

    def _take_turn(self) -> None:
        self._main_idle.wait(MAX_TURN_WAIT_S)

    # -- jobs ------------------------------------------------------------------------------------
    def submit(self, keys: Sequence[ChunkKey], planet: PlanetSettings, tag=None,
               transitions: Sequence[int] | None = None, prepare: Callable | None = None) -> JobHandle:
        """Queue a job; returns its handle, which alone reads its batches (poll, take, collect).
        transitions: per key, the faces that get transition cells (default none). tag: the caller's
        marker, carried by each batch. prepare: a function of (meshes, planet) returning a list, run on
        the generator thread after each batch: work on the meshes that the caller's thread (Blender's
        main thread) would otherwise do; collect_prepared() returns what it made."""
        if not isinstance(planet, PlanetSettings):
            raise ValueError(f"planet must be PlanetSettings, got {type(planet).__name__}")
        if not self.running:
            raise RuntimeError("the generator is not running: call start() first")
        keys = _validate_keys(keys)
        masks = check_transitions(keys, transitions) if transitions is not None else None
        handle = JobHandle(next(self._ids), len(keys), tag)
        self._jobs.put(Job(handle.job_id, keys, planet, handle, masks, prepare))
        return handle

    def cancel_all(self) -> None:
        """Cancel every job: the queued ones at once (their handles finish), the running one after
        the batch in progress."""
        running = self._running
        if running is not None:
            running.handle.cancel()
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
            if job is _STOP:
                self._jobs.put(job)
                break
            job.handle.cancel()
            job.handle.put(BatchResult(job.job_id, job.handle.tag, done=True))

    def generate(self, keys: Sequence[ChunkKey], planet: PlanetSettings, timeout: float = 600.0,
                 transitions: Sequence[int] | None = None) -> list[ChunkMesh]:
        """Synchronous: submit one job and wait for all its meshes (the headless entry point)."""
        return self.submit(keys, planet, transitions=transitions).collect(timeout)

    # -- the thread ------------------------------------------------------------------------------
    def _make_backend(self):
        if self.requested == "cpu":
            self.fallback_reason = "CPU backend requested"
            return ReferenceBackend()
        from .gl_backend import GlBackend, GlUnavailable
        from .wgpu_backend import WgpuBackend
        from .wgpu_context import WgpuUnavailable

        choices = {"opengl": [GlBackend], "wgpu": [WgpuBackend]}.get(self.requested, [GlBackend, WgpuBackend])
        reasons = []
        for make in choices:
            try:
                return make(**self._gl_options)
            except (GlUnavailable, WgpuUnavailable) as exc:
                reasons.append(str(exc))
        if self.requested != "auto":
            raise RuntimeError("; ".join(reasons))
        self.fallback_reason = "; ".join(reasons)
        return ReferenceBackend()

    def _run(self) -> None:
        _lower_priority()  # before the backend: llvmpipe's and the CPU pool's threads inherit it
        try:
            backend = self._make_backend()
        except Exception as exc:  # noqa: BLE001 - reported to start()
            self.start_error = f"could not start the GPU backend: {exc}"
            self._ready.set()
            return
        self.backend_name = backend.name
        self.cache_family = getattr(backend, "cache_family", "exact")
        if hasattr(backend, "take_turn"):
            backend.take_turn = self._take_turn
        self._ready.set()
        try:
            while True:
                job = self._jobs.get()
                if job is _STOP:
                    return
                self._running = job
                self._run_job(backend, job)
                self._running = None
        finally:
            backend.close()

    def _run_job(self, backend, job: Job) -> None:
        step = self.generator.batch_chunks
        starts = range(0, len(job.keys), step) or [0]
        handle = job.handle
        for start in starts:
            if handle.cancelled:
                handle.put(BatchResult(job.job_id, handle.tag, done=True))
                return
            t0 = time.perf_counter()
            try:
                masks = job.transitions[start : start + step] if job.transitions else None
                meshes = self._make(backend, job.keys[start : start + step], job.planet, step, masks)
                if job.prepare is not None:
                    self._take_turn()
                prepared = job.prepare(meshes, job.planet) if job.prepare is not None else []
            except Exception:  # noqa: BLE001 - the worker survives a failed job
                handle.put(BatchResult(job.job_id, handle.tag, done=True, error=traceback.format_exc()))
                return
            self.last_stats = getattr(backend, "last", None)
            done = start + step >= len(job.keys)
            handle.put(BatchResult(job.job_id, handle.tag, meshes, done, None, time.perf_counter() - t0, prepared))

    def _make(self, backend, keys, planet, step: int, masks) -> list[ChunkMesh]:
        """The batch's meshes in order: those the disk cache has, the rest generated (and kept there)."""
        cache = self.cache
        if cache is None:
            return backend.generate(keys, planet, batch_chunks=step, transitions=masks)
        masks = list(masks) if masks is not None else [0] * len(keys)
        family = self.cache_family
        meshes = cache.read(planet, keys, masks, family)
        missing = [i for i, mesh in enumerate(meshes) if mesh is None]
        if missing:
            made = backend.generate([keys[i] for i in missing], planet, batch_chunks=step,
                                    transitions=[masks[i] for i in missing])
            cache.write(planet, made, family)
            for i, mesh in zip(missing, made):
                meshes[i] = mesh
        return meshes
