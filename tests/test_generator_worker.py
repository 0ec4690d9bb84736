"""The generator thread (ChunkWorker): starting and stopping, batches, cancelling, the CPU fallback when
OpenGL is missing, a failing job, polling, collecting, taking and waiting, the prepare step, a busy
main thread, and its threads' lower priority."""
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


def test_worker_batches_arrive_separately_and_cancelled_jobs_are_dropped():
    keys = surface_keys(NOISY, 0, 24)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        stale = worker.submit(keys, NOISY, tag="old")
        worker.cancel(stale)
        fresh = worker.submit(keys, NOISY, tag="new")
        results = []
        while not (results and results[-1].done):
            results.extend(worker.poll())
            threading.Event().wait(0.01)
        assert {r.job_id for r in results} == {fresh} and {r.tag for r in results} == {"new"}
        assert len(results) == 3 and sum(len(r.meshes) for r in results) == len(keys)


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


def test_synchronous_generate_keeps_other_jobs_results_for_poll():
    keys = surface_keys(NOISY, 1)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        live_job = worker.submit(keys, NOISY, tag="live planet")
        assert len(worker.generate(keys[:3], NOISY)) == 3  # reads past the live job's batches
        results = []
        while not any(r.done for r in results):
            results.extend(r for r in worker.poll() if r.job_id == live_job)
            threading.Event().wait(0.01)
        assert sum(len(r.meshes) for r in results) == len(keys)


def test_poll_leaves_the_results_of_jobs_submitted_for_collect():
    keys = surface_keys(NOISY, 1)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        owned = worker.submit(keys[:20], NOISY, collect=True)  # a look-ahead job, taken a frame later
        live_job = worker.submit(keys[:5], NOISY, tag="live planet")
        results = []
        while not any(r.done for r in results):
            results.extend(worker.poll())
            threading.Event().wait(0.01)
        assert {r.job_id for r in results} == {live_job}  # the owned job's three batches stayed behind
        assert worker.finished(owned)  # it ran before the live job
        meshes = worker.collect(owned)
        assert [m.key for m in meshes] == keys[:20]
        dropped = worker.submit(keys[:20], NOISY, collect=True)  # nobody will collect it
        worker.discard(dropped)
        assert len(worker.generate(keys[:3], NOISY)) == 3  # reads past whatever it left
        worker.poll()
        assert dropped not in worker._owned and not worker._held and dropped not in worker._cancelled


def test_finished_says_when_a_collected_job_is_done():
    keys = surface_keys(NOISY, 0, 160)  # 20 batches: never done the moment it is queued
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        job = worker.submit(keys, NOISY, collect=True)
        assert not worker.finished(job)
        while not worker.finished(job):
            threading.Event().wait(0.005)
        assert len(worker.collect(job)) == len(keys)


def test_a_collected_job_can_be_taken_batch_by_batch():
    """take() hands over each batch as it is made (a bake welds one while the next generates): every
    chunk once, in order; leaving batches() early drops the rest; a failed job raises there."""
    keys = surface_keys(NOISY, 0, 40)
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        job = worker.submit(keys, NOISY, collect=True)
        ready, done = worker.take(job)  # no wait: what is ready now, perhaps nothing
        rest = [] if done else [m for batch in worker.batches(job) for m in batch]
        taken = [m.key for m in ready + rest]
        assert taken == keys and job not in worker._owned
        job = worker.submit(keys, NOISY, collect=True)
        first = next(iter(worker.batches(job)))  # the generator closes: the job is dropped
        assert 0 < len(first) < len(keys) and job not in worker._owned
        assert [m.key for m in worker.generate(keys[:3], NOISY)] == keys[:3]  # it reads past the rest
        worker.poll()
        assert not worker._held and job not in worker._cancelled
        failing = worker.submit([(0, 2**28, 0, 0)], NOISY, collect=True)  # past the int32 lattice
        with pytest.raises(RuntimeError, match="int32 lattice"):
            list(worker.batches(failing))
        assert failing not in worker._owned and worker.generate(keys[:2], NOISY)


def test_wait_gives_up_at_its_deadline_and_keeps_the_job():
    """A frame with no time left waits no longer than its deadline, and the job runs on: a later wait
    (or collect) gets every mesh, a live job's results meanwhile still reach poll()."""
    keys = surface_keys(NOISY, 0, 160)  # 20 batches: far longer than the 2 ms deadline
    with ChunkWorker("gpu", GeneratorSettings(batch_chunks=8)) as worker:
        job = worker.submit(keys, NOISY, collect=True)
        live_job = worker.submit(keys[:3], NOISY, tag="live planet")
        t0 = time.perf_counter()
        assert not worker.wait(job, t0 + 0.002)
        waited = time.perf_counter() - t0
        assert worker.wait(job, time.perf_counter() + 600)
        assert waited < 0.5 * (time.perf_counter() - t0)  # gave up long before the job was done
        assert worker.wait(job, time.perf_counter() - 1)  # finished: true at once, whatever the deadline
        meshes = worker.collect(job)
        assert [m.key for m in meshes] == keys
        results = []
        while not any(r.done for r in results):
            results.extend(worker.poll())
            threading.Event().wait(0.01)
        assert {r.job_id for r in results} == {live_job}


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
        job = worker.submit(keys, NOISY, collect=True, prepare=prepare)
        meshes, prepared = worker.collect_prepared(job)
        assert prepared == [(m.key, m.triangle_count, NOISY.voxel_size) for m in meshes]
        assert [m.key for m in meshes] == keys and threads and threading.get_ident() not in threads
        with pytest.raises(RuntimeError, match="no pieces today"):
            worker.collect(worker.submit(keys[:3], NOISY, collect=True, prepare=broken))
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
            assert worker.poll() == []  # waiting at its first Python step
        results = []
        while not any(r.done for r in results):
            results.extend(worker.poll())
            threading.Event().wait(0.01)
        assert {r.job_id for r in results} == {job}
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
