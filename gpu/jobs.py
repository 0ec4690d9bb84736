"""A job for the generator thread and the handle its caller holds: each submitted job has its own
queue of finished batches, which only its handle reads, so callers never read past each other's
results."""

from __future__ import annotations

import queue
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field

from ..core.chunks import ChunkKey
from ..core.settings import PlanetSettings
from .mesh import ChunkMesh


@dataclass
class BatchResult:
    job_id: int
    tag: object
    meshes: list[ChunkMesh] = field(default_factory=list)
    done: bool = False  # last batch of its job
    error: str | None = None
    seconds: float = 0.0
    prepared: list = field(default_factory=list)  # what the job's prepare function made of `meshes`


@dataclass
class Job:
    job_id: int
    keys: list[ChunkKey]
    planet: PlanetSettings
    handle: JobHandle
    transitions: list[int] | None = None  # per key: faces meeting a coarser chunk (lod/transitions.py)
    prepare: Callable | None = None  # (meshes, planet) -> list, run on the generator thread (submit)


class JobHandle:
    """One submitted job, as its caller sees it: poll it for the batches made so far, wait for it,
    take its meshes a batch at a time or all at once, or cancel it. The generator thread puts each
    finished batch on the handle's own queue; the handle takes them in as it is asked."""

    def __init__(self, job_id: int, size: int, tag=None) -> None:
        self.job_id, self.size, self.tag = job_id, size, tag  # tag: the caller's marker, carried by its batches
        self.cancelled = False  # read by the generator thread before each batch
        self._queue: queue.Queue = queue.Queue()
        self._parts: list[BatchResult] = []  # taken in, not yet handed out
        self._made = 0  # chunks made so far (for progress)
        self._done = False  # its last batch is taken in

    # -- the generator thread's side ---------------------------------------------------------------
    def put(self, result: BatchResult) -> None:
        self._queue.put(result)

    # -- the caller's side -------------------------------------------------------------------------
    def cancel(self) -> None:
        """Stop after the batch in progress; what was made and not taken is dropped."""
        self.cancelled = True

    def _take_in(self, timeout: float | None = 0.0) -> bool:
        """Take in the finished batches, waiting up to `timeout` seconds for one if none is ready
        (None: no wait); returns whether any came."""
        came = False
        while not self._done:
            try:
                result = self._queue.get(timeout=timeout) if timeout and not came else self._queue.get_nowait()
            except queue.Empty:
                break
            came = True
            self._parts.append(result)
            self._made += len(result.meshes)
            self._done = result.done
        return came

    def finished(self) -> bool:
        """Whether its last batch is made (a cancelled job's too, once the generator stopped it)."""
        self._take_in()
        return self._done

    def chunks_done(self) -> int:
        """How many of its chunks are made so far (for progress bars)."""
        self._take_in()
        return self._made

    def wait(self, until: float) -> bool:
        """Wait, at most until `until` (a time.perf_counter() time), for it to finish; returns
        finished(). The job runs on either way: a frame with no time left leaves it to a later one."""
        while not self.finished():
            remaining = until - time.perf_counter()
            if remaining <= 0 or not self._take_in(remaining):
                return self.finished()
        return True

    def poll(self) -> list[BatchResult]:
        """The batches finished since the last poll, without waiting (a live planet's tick)."""
        self._take_in()
        out, self._parts = self._parts, []
        return out

    def take(self, timeout: float = 0.0) -> tuple[list[ChunkMesh], bool]:
        """The meshes made since the last take(), waiting up to timeout seconds for a batch when none
        is ready, and whether the job is done. The caller works on each batch while the generator makes
        the next. Raises RuntimeError when the job failed."""
        self._take_in()
        if not self._parts and not self._done:
            self._take_in(timeout)
        ready, self._parts = self._parts, []
        if ready and ready[-1].error:  # a failed batch is its job's last
            raise RuntimeError(ready[-1].error)
        return [mesh for result in ready for mesh in result.meshes], self._done

    def batches(self, timeout: float = 600.0) -> Iterator[list[ChunkMesh]]:
        """Its meshes a batch at a time as they are made (see take); raises TimeoutError when no batch
        comes for timeout seconds. Leaving early cancels the rest."""
        try:
            while True:
                meshes, done = self.take(timeout)
                if not meshes and not done:
                    raise TimeoutError("chunk generation timed out")
                yield meshes
                if done:
                    return
        finally:
            if not self._done:
                self.cancel()

    def collect(self, timeout: float = 600.0) -> list[ChunkMesh]:
        """Wait for all its meshes (the caller may work meanwhile: the generator releases the GIL
        while the GPU runs). Raises RuntimeError when the job failed, TimeoutError (and cancels it)
        when no batch comes for timeout seconds."""
        return self.collect_prepared(timeout)[0]

    def collect_prepared(self, timeout: float = 600.0) -> tuple[list[ChunkMesh], list]:
        """collect(), with what the job's prepare function made of its meshes (see submit)."""
        while not self.finished():
            if not self._take_in(timeout):
                self.cancel()
                raise TimeoutError("chunk generation timed out")
        parts, self._parts = self._parts, []
        meshes: list[ChunkMesh] = []
        prepared: list = []
        for result in parts:
            if result.error:
                raise RuntimeError(result.error)
            meshes.extend(result.meshes)
            prepared.extend(result.prepared)
        return meshes, prepared
