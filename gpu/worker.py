"""One thread owns the GPU context; jobs go in and batches of chunk meshes come out through queues.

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
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass, field

from ..core.chunks import ChunkKey, is_chunk_key
from ..core.settings import PlanetSettings
from .generator_settings import GeneratorSettings
from .mesh import ChunkMesh
from .reference import ReferenceBackend, check_transitions

# auto: the first that starts of OpenGL, wgpu, CPU; gpu: of OpenGL and wgpu, else an error; opengl, wgpu,
# cpu: that one only.
BACKENDS = ("auto", "gpu", "opengl", "wgpu", "cpu")
_STOP = object()


@dataclass
class Job:
    job_id: int
    keys: list[ChunkKey]
    planet: PlanetSettings
    tag: object = None  # caller's marker (plan id, settings hash) for discarding stale results
    transitions: list[int] | None = None  # per key: faces meeting a coarser chunk (lod/transitions.py)
    prepare: Callable | None = None  # (meshes, planet) -> list, run on the generator thread (submit)


@dataclass
class BatchResult:
    job_id: int
    tag: object
    meshes: list[ChunkMesh] = field(default_factory=list)
    done: bool = False  # last batch of its job
    error: str | None = None
    seconds: float = 0.0
    prepared: list = field(default_factory=list)  # what the job's prepare function made of `meshes`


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
        self._results: queue.Queue = queue.Queue()
        self._cancelled: set[int] = set()
        self._held: list[BatchResult] = []  # other jobs' results that a synchronous generate() read past
        self._owned: dict[int, list[BatchResult]] = {}  # collect=True jobs: results poll() read past
        self._lock = threading.Lock()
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
               transitions: Sequence[int] | None = None, collect: bool = False,
               prepare: Callable | None = None) -> int:
        """Queue a job; transitions: per key, the faces that get transition cells (default none).
        collect: only collect() takes its results, which poll() (a live planet's) then leaves alone,
        however long the job stays uncollected. prepare: a function of (meshes, planet) returning a
        list, run on the generator thread after each batch: work on the meshes that the caller's
        thread (Blender's main thread) would otherwise do; collect_prepared() returns what it made."""
        if not isinstance(planet, PlanetSettings):
            raise ValueError(f"planet must be PlanetSettings, got {type(planet).__name__}")
        if not self.running:
            raise RuntimeError("the generator is not running: call start() first")
        keys = _validate_keys(keys)
        masks = check_transitions(keys, transitions) if transitions is not None else None
        job = Job(next(self._ids), keys, planet, tag, masks, prepare)
        if collect:
            self._owned[job.job_id] = []
        self._jobs.put(job)
        return job.job_id

    def cancel(self, job_id: int) -> None:
        with self._lock:
            self._cancelled.add(job_id)

    def discard(self, job_id: int) -> None:
        """Cancel a job submitted with collect=True that nobody will collect, and drop its results."""
        self._owned.pop(job_id, None)
        self.cancel(job_id)

    def cancel_all(self) -> None:
        """Drop every queued job (the batch running now still finishes, and its result is dropped)."""
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
            if job is _STOP:
                self._jobs.put(job)
                break
            self.cancel(job.job_id)
        self.drain()

    def poll(self) -> list[BatchResult]:
        """Finished batches so far, without waiting; results of cancelled jobs are left out."""
        out = []
        held, self._held = self._held, []
        pending = iter(held)
        while True:
            result = next(pending, None)
            if result is None:
                try:
                    result = self._results.get_nowait()
                except queue.Empty:
                    return out
            if result.job_id in self._owned:
                self._owned[result.job_id].append(result)  # for its collect()
                continue
            with self._lock:
                if result.job_id in self._cancelled:
                    if result.done:
                        self._cancelled.discard(result.job_id)
                    continue
            out.append(result)

    def drain(self) -> None:
        self.poll()

    def generate(self, keys: Sequence[ChunkKey], planet: PlanetSettings, timeout: float = 600.0,
                 transitions: Sequence[int] | None = None):
        """Synchronous: submit one job and wait for all its meshes (the headless entry point)."""
        return self.collect(self.submit(keys, planet, transitions=transitions), timeout)

    def finished(self, job_id: int) -> bool:
        """Whether a job submitted with collect=True has finished (collect() then returns at once);
        True too for a job this worker does not hold for collect()."""
        parts = self._owned.get(job_id)
        while parts is not None and not (parts and parts[-1].done):
            try:
                result = self._results.get_nowait()
            except queue.Empty:
                return False
            self._set_aside(result)
        return True

    def chunks_done(self, job_id: int) -> int:
        """How many chunks of a job submitted with collect=True are made so far (for progress bars)."""
        self.finished(job_id)  # takes in the batches that are ready
        return sum(len(result.meshes) for result in self._owned.get(job_id, ()))

    def wait(self, job_id: int, until: float) -> bool:
        """Wait, at most until `until` (a time.perf_counter() time), for a job submitted with
        collect=True to finish; returns finished(job_id). The job runs on either way: a frame that
        has no time left leaves it to a later one."""
        while not self.finished(job_id):
            remaining = until - time.perf_counter()
            if remaining <= 0:
                return False
            try:
                self._set_aside(self._results.get(timeout=remaining))
            except queue.Empty:
                return self.finished(job_id)
        return True

    def take(self, job_id: int, timeout: float = 0.0) -> tuple[list[ChunkMesh], bool]:
        """For a job submitted with collect=True: the meshes made since the last take(), waiting up to
        timeout seconds for a batch when none is ready, and whether the job is done (it is then
        forgotten, as after collect()). The caller works on each batch while the generator makes the
        next. Raises RuntimeError when the job failed."""
        parts = self._owned[job_id]
        until = time.perf_counter() + timeout
        self.finished(job_id)  # takes in the batches that are ready
        while not parts:
            remaining = until - time.perf_counter()
            if remaining <= 0:
                return [], False
            try:
                self._set_aside(self._results.get(timeout=remaining))
            except queue.Empty:
                return [], False
        ready = list(parts)
        parts.clear()
        done = ready[-1].done  # a failed batch is its job's last
        if done:
            self._owned.pop(job_id, None)
            with self._lock:
                self._cancelled.discard(job_id)
            if ready[-1].error:
                raise RuntimeError(ready[-1].error)
        return [mesh for result in ready for mesh in result.meshes], done

    def batches(self, job_id: int, timeout: float = 600.0) -> Iterator[list[ChunkMesh]]:
        """The meshes of a job submitted with collect=True, a batch at a time as they are made (see
        take); raises TimeoutError when no batch comes for timeout seconds."""
        try:
            while True:
                meshes, done = self.take(job_id, timeout)
                if not meshes and not done:
                    raise TimeoutError("chunk generation timed out")
                yield meshes
                if done:
                    return
        finally:
            if job_id in self._owned:  # left early: nobody takes the rest
                self.discard(job_id)

    def _set_aside(self, result: BatchResult) -> None:
        """Keep a result read while looking for another job's: for its collect(), or for poll()."""
        if result.job_id in self._owned:
            self._owned[result.job_id].append(result)
        else:
            self._held.append(result)  # another job's (a live planet's): poll() hands it on

    def collect(self, job_id: int, timeout: float = 600.0) -> list[ChunkMesh]:
        """Wait for all the meshes of a submitted job (the caller may work meanwhile: the generator
        releases the GIL while the GPU runs). Raises RuntimeError when the job failed."""
        return self.collect_prepared(job_id, timeout)[0]

    def collect_prepared(self, job_id: int, timeout: float = 600.0) -> tuple[list[ChunkMesh], list]:
        """collect(), with what the job's prepare function made of its meshes (see submit)."""
        parts = self._owned.pop(job_id, [])
        while not (parts and parts[-1].done):
            try:
                result = self._results.get(timeout=timeout)
            except queue.Empty:
                self.cancel(job_id)
                raise TimeoutError("chunk generation timed out") from None
            if result.job_id == job_id:
                parts.append(result)
            else:
                self._set_aside(result)
        with self._lock:
            self._cancelled.discard(job_id)
        meshes: list[ChunkMesh] = []
        prepared: list = []
        for result in parts:
            if result.error:
                raise RuntimeError(result.error)
            meshes.extend(result.meshes)
            prepared.extend(result.prepared)
        return meshes, prepared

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
        if hasattr(backend, "take_turn"):
            backend.take_turn = self._take_turn
        self._ready.set()
        try:
            while True:
                job = self._jobs.get()
                if job is _STOP:
                    return
                self._run_job(backend, job)
        finally:
            backend.close()

    def _run_job(self, backend, job: Job) -> None:
        step = self.generator.batch_chunks
        starts = range(0, len(job.keys), step) or [0]
        for start in starts:
            with self._lock:
                if job.job_id in self._cancelled:
                    self._results.put(BatchResult(job.job_id, job.tag, done=True))
                    return
            t0 = time.perf_counter()
            try:
                masks = job.transitions[start : start + step] if job.transitions else None
                meshes = backend.generate(job.keys[start : start + step], job.planet, batch_chunks=step,
                                          transitions=masks)
                if job.prepare is not None:
                    self._take_turn()
                prepared = job.prepare(meshes, job.planet) if job.prepare is not None else []
            except Exception:  # noqa: BLE001 - the worker survives a failed job
                self._results.put(BatchResult(job.job_id, job.tag, done=True, error=traceback.format_exc()))
                return
            self.last_stats = getattr(backend, "last", None)
            done = start + step >= len(job.keys)
            self._results.put(BatchResult(job.job_id, job.tag, meshes, done, None, time.perf_counter() - t0, prepared))
