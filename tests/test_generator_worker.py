"""The generator thread (ChunkWorker) and the handle of each job it runs (JobHandle): starting and
stopping, batches, cancelling, the CPU fallback when OpenGL is missing, a failing job, polling,
collecting, taking and waiting, the prepare step, a busy main thread, and its threads' lower
priority."""
import os
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest
from helpers import NOISY, digest, surface_keys
from voxel_planets.gpu import ChunkWorker, GeneratorSettings
from voxel_planets.gpu.reference import ReferenceBackend, cpu_threads

ROOT = Path(__file__).resolve().parent.parent

def test_worker_start_stop_twenty_times_leaves_no_threads():
    before = {t.ident for t in threading.enumerate()}
    keys = surface_keys(NOISY, 2)
    for _ in range(20):
        worker = ChunkWorker("gpu").start()
        backend_thread = worker._thread
        assert worker.generate(keys, NOISY)
        worker.stop()
        assert not backend_thread.is_alive() and not worker.running
    assert {t.ident for t in threading.enumerate()} <= before


def poll_until_done(job) -> list:
    results = []
    while not (results and results[-1].done):
        results.extend(job.poll())
        threading.Event().wait(0.01)
    return results


def test_worker_batches_arrive_separately_and_cancelled_jobs_stop():
    keys = surface_keys(NOISY, 0, 24)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        stale = worker.submit(keys, NOISY, tag="old")
        stale.cancel()
        fresh = worker.submit(keys, NOISY, tag="new")
        results = poll_until_done(fresh)
        assert {r.job_id for r in results} == {fresh.job_id} and {r.tag for r in results} == {"new"}
        assert len(results) == 3 and sum(len(r.meshes) for r in results) == len(keys)
        assert stale.finished() and stale.chunks_done() < len(keys)  # stopped at a batch boundary


def test_cpu_fallback_reports_why_and_computes_the_same(monkeypatch):
    from voxel_planets.gpu import gl_backend, wgpu_context

    def no_gl():
        raise gl_backend.GlUnavailable("no OpenGL 4.3 compute through EGL (test)")

    def no_wgpu(power_preference="high-performance", f64=True):
        raise wgpu_context.WgpuUnavailable("no WebGPU adapter (test)")

    monkeypatch.setattr(gl_backend, "create_context", no_gl)
    monkeypatch.setattr(wgpu_context, "request_device", no_wgpu)
    keys = surface_keys(NOISY, 2)
    with ChunkWorker("auto") as worker:
        assert worker.fallback_reason == "no OpenGL 4.3 compute through EGL (test); no WebGPU adapter (test)"
        assert worker.backend_name == ReferenceBackend().name  # with its thread count: every core
        assert f"{cpu_threads()} thread" in worker.backend_name
        cpu = worker.generate(keys, NOISY)
    monkeypatch.undo()
    with ChunkWorker("gpu") as worker:
        gpu = worker.generate(keys, NOISY)
    assert [m.triangle_count for m in cpu] == [m.triangle_count for m in gpu]


def test_worker_survives_a_failing_job():
    with ChunkWorker("gpu") as worker:
        too_far = (0, 2**28, 0, 0)  # origin past the GPU's int32 lattice
        with pytest.raises(RuntimeError, match="int32 lattice"):
            worker.generate([too_far], NOISY)
        assert worker.running and worker.generate(surface_keys(NOISY, 2), NOISY)


def test_each_job_reads_only_its_own_batches():
    """A synchronous generate, a live job polled each tick and a look-ahead job collected a frame
    later run side by side: each handle gets its own chunks, all of them, in order."""
    keys = surface_keys(NOISY, 1)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        ahead = worker.submit(keys[:20], NOISY)  # a look-ahead job, taken a frame later
        live = worker.submit(keys, NOISY, tag="live planet")
        assert [m.key for m in worker.generate(keys[:3], NOISY)] == keys[:3]
        results = poll_until_done(live)
        assert [m.key for r in results for m in r.meshes] == keys
        assert ahead.finished()  # it ran before the live job
        assert [m.key for m in ahead.collect()] == keys[:20]
        dropped = worker.submit(keys[:20], NOISY)  # nobody will collect it
        dropped.cancel()
        assert len(worker.generate(keys[:3], NOISY)) == 3  # the worker goes on past it
        assert dropped.finished() and dropped.chunks_done() < 20


def test_finished_and_chunks_done_follow_a_job():
    keys = surface_keys(NOISY, 0, 160)  # 20 batches: never done the moment it is queued
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        job = worker.submit(keys, NOISY)
        assert not job.finished()
        seen = [job.chunks_done()]
        while not job.finished():
            threading.Event().wait(0.005)
            seen.append(job.chunks_done())
        assert seen == sorted(seen) and seen[-1] == len(keys) and seen[-1] % 8 == 0
        assert len(job.collect()) == len(keys)


def test_a_job_can_be_taken_batch_by_batch():
    """take() hands over each batch as it is made (a bake welds one while the next generates): every
    chunk once, in order; leaving batches() early cancels the rest; a failed job raises there."""
    keys = surface_keys(NOISY, 0, 40)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        job = worker.submit(keys, NOISY)
        ready, done = job.take()  # no wait: what is ready now, perhaps nothing
        rest = [] if done else [m for batch in job.batches() for m in batch]
        assert [m.key for m in ready + rest] == keys and job.finished()
        job = worker.submit(keys, NOISY)
        first = next(iter(job.batches()))  # the generator closes: the job is cancelled
        assert 0 < len(first) < len(keys) and job.cancelled
        assert [m.key for m in worker.generate(keys[:3], NOISY)] == keys[:3]  # the worker goes on
        failing = worker.submit([(0, 2**28, 0, 0)], NOISY)  # past the int32 lattice
        with pytest.raises(RuntimeError, match="int32 lattice"):
            list(failing.batches())
        assert worker.generate(keys[:2], NOISY)


def test_wait_gives_up_at_its_deadline_and_keeps_the_job():
    """A frame with no time left waits no longer than its deadline, and the job runs on: a later wait
    (or collect) gets every mesh, a live job's results meanwhile still reach its poll()."""
    keys = surface_keys(NOISY, 0, 160)  # 20 batches: far longer than the 2 ms deadline
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        job = worker.submit(keys, NOISY)
        live = worker.submit(keys[:3], NOISY, tag="live planet")
        t0 = time.perf_counter()
        assert not job.wait(t0 + 0.002)
        waited = time.perf_counter() - t0
        assert job.wait(time.perf_counter() + 600)
        assert waited < 0.5 * (time.perf_counter() - t0)  # gave up long before the job was done
        assert job.wait(time.perf_counter() - 1)  # finished: true at once, whatever the deadline
        assert [m.key for m in job.collect()] == keys
        assert [m.key for r in poll_until_done(live) for m in r.meshes] == keys[:3]


def test_cancel_all_finishes_every_handle():
    """A file load cancels every job: the queued ones finish at once, the running one after its batch,
    so nothing waits on them for ever."""
    keys = surface_keys(NOISY, 0, 160)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        jobs = [worker.submit(keys, NOISY) for _ in range(3)]
        worker.cancel_all()
        assert all(job.wait(time.perf_counter() + 60) for job in jobs)
        assert sum(job.chunks_done() for job in jobs) < len(keys)
        assert worker.generate(keys[:2], NOISY)


def test_a_job_prepares_its_meshes_on_the_generator_thread():
    """prepare runs after each batch on the generator thread, and its results come back with the
    meshes, in order; a prepare that raises fails its job (collect raises) and the worker goes on."""
    keys = surface_keys(NOISY, 0, 20)
    threads = set()

    def prepare(meshes, planet):
        threads.add(threading.get_ident())
        return [(m.key, m.triangle_count, planet.voxel_size) for m in meshes]

    def broken(meshes, planet):
        raise ValueError("no pieces today")

    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        meshes, prepared = worker.submit(keys, NOISY, prepare=prepare).collect_prepared()
        assert prepared == [(m.key, m.triangle_count, NOISY.voxel_size) for m in meshes]
        assert [m.key for m in meshes] == keys and threads and threading.get_ident() not in threads
        with pytest.raises(RuntimeError, match="no pieces today"):
            worker.submit(keys[:3], NOISY, prepare=broken).collect()
        assert len(worker.generate(keys[:3], NOISY)) == 3


def test_the_generator_waits_for_a_busy_main_thread_then_makes_the_same_meshes(monkeypatch):
    """While the main thread works a live tick (main_thread_busy) the generator stops before its Python
    steps, so no batch comes back; after the tick the job goes on and makes what it makes anyway."""
    from voxel_planets.gpu import worker as worker_module

    monkeypatch.setattr(worker_module, "MAX_TURN_WAIT_S", 30.0)  # no timeout within the test
    keys = surface_keys(NOISY, 0, 12)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=4)) as worker:
        expected = worker.generate(keys, NOISY)
        with worker.main_thread_busy():
            job = worker.submit(keys, NOISY, tag="live", prepare=lambda meshes, planet: [len(meshes)])
            threading.Event().wait(0.5)
            assert job.poll() == []  # waiting at its first Python step
        results = poll_until_done(job)
        assert digest([m for r in results for m in r.meshes]) == digest(expected)
        assert [n for r in results for n in r.prepared] == [4, 4, 4]


_NICE_OF_THREADS = """
import sys, threading
from pathlib import Path
sys.path[:0] = [sys.argv[1], sys.argv[1] + "/tests"]
from tools import repo_package
repo_package.load()
from helpers import NOISY, surface_keys
from voxel_planets.gpu import ChunkWorker

def nice(tid):
    stat = Path(f"/proc/self/task/{tid}/stat").read_text()
    return int(stat[stat.rindex(")") + 2 :].split()[16])

with ChunkWorker("gpu") as worker:
    worker.generate(surface_keys(NOISY, 0, 2), NOISY)
    for task in Path("/proc/self/task").iterdir():
        name = (task / "comm").read_text().strip()
        role = ("main" if int(task.name) == threading.get_native_id() else
                "generator" if int(task.name) == worker._thread.native_id else
                "llvmpipe" if name.startswith("llvmpipe") else "other")
        print(role, nice(int(task.name)))
"""


@pytest.mark.subprocess
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="per-thread nice values are Linux's")
def test_the_generator_thread_and_its_threads_run_at_a_lower_priority():
    """In a fresh process, as in Blender, where the generator makes the only GL context: its thread and
    the driver's threads it starts run at GENERATOR_NICE, the main thread as it was."""
    from voxel_planets.gpu.worker import GENERATOR_NICE

    out = subprocess.run([sys.executable, "-c", _NICE_OF_THREADS, str(ROOT)], capture_output=True, text=True,
                         timeout=300, check=True).stdout.split("\n")
    nice = [line.split() for line in out if line.strip()]
    by_role = {role: [int(n) for r, n in nice if r == role] for role in ("main", "generator", "llvmpipe")}
    ours = os.nice(0)  # the child starts at this process's nice value
    assert by_role["main"] == [ours] and by_role["generator"] == [max(ours, GENERATOR_NICE)]
    assert all(n >= GENERATOR_NICE for n in by_role["llvmpipe"])
