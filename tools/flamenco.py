"""Flamenco, Blender's render farm, on this machine for the farm tests and benchmark: build its Manager
and Worker once from the source tarball (cached by the tarball's digest), then run a Manager and
Workers on loopback, submit jobs through its REST API and wait for them.

Everything listens on and talks to 127.0.0.1 only (the Manager's autodiscovery, SSDP broadcasts, is
off), and every process started here dies with the Python process that started it (Linux's parent
death signal), or at its time limit.

    python tools/flamenco.py build      # build (or find) the binaries, print their folder
"""

from __future__ import annotations

import ctypes
import hashlib
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tarfile
import tempfile
import time
import urllib.error
import urllib.request
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
JOB_TYPES = ROOT / "farm" / "flamenco" / "scripts"
STANDIN = ROOT / "tests" / "farm" / "blender_standin.py"


class FlamencoMissing(RuntimeError):
    """The source or the Go toolchain is not on this machine; the message says which."""


def source_tarball() -> Path:
    """Flamenco's source: VOXEL_PLANETS_FLAMENCO_SRC, else the shared folder beside the checkout."""
    chosen = os.environ.get("VOXEL_PLANETS_FLAMENCO_SRC")
    if chosen:
        path = Path(chosen)
        if not path.is_file():
            raise FlamencoMissing(f"VOXEL_PLANETS_FLAMENCO_SRC={chosen} is not a file")
        return path
    found = sorted((ROOT.parent / "shared" / "flamenco").glob("flamenco-*-src.tar.gz"))
    if not found:
        raise FlamencoMissing(f"no Flamenco source tarball in {ROOT.parent / 'shared' / 'flamenco'} "
                              "(set VOXEL_PLANETS_FLAMENCO_SRC)")
    return found[-1]


def cache_root() -> Path:
    return Path(os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache") / "voxel-planets" / "flamenco"


def build() -> Path:
    """The folder holding flamenco-manager and flamenco-worker, built from the tarball if not yet."""
    tarball = source_tarball()
    digest = hashlib.sha256(tarball.read_bytes()).hexdigest()[:16]
    out = cache_root() / digest
    if (out / "flamenco-manager").is_file() and (out / "flamenco-worker").is_file():
        return out
    go = shutil.which("go") or ("/usr/local/go/bin/go" if Path("/usr/local/go/bin/go").exists() else None)
    if go is None:
        raise FlamencoMissing("the Go toolchain is missing (go on PATH or /usr/local/go/bin/go)")
    with tempfile.TemporaryDirectory(prefix="flamenco-build-") as tmp:
        with tarfile.open(tarball) as tar:
            tar.extractall(tmp, filter="data")
        (src,) = [p for p in Path(tmp).iterdir() if p.is_dir()]
        env = {**os.environ, "GOTOOLCHAIN": "local", "CGO_ENABLED": "0"}
        staging = out.with_name(out.name + ".partial")
        shutil.rmtree(staging, ignore_errors=True)
        staging.mkdir(parents=True)
        subprocess.run([go, "mod", "download"], cwd=src, env=env, check=True)
        subprocess.run([go, "build", "-p", str(os.cpu_count() or 2), "-o", str(staging) + "/",
                        "./cmd/flamenco-manager", "./cmd/flamenco-worker"], cwd=src, env=env, check=True)
        shutil.rmtree(out, ignore_errors=True)
        staging.rename(out)  # whole or not at all: another run sees both binaries or builds them
    return out


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _die_with_parent() -> None:
    """Run in the child before exec: SIGTERM when the process that started it dies (Linux)."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)  # PR_SET_PDEATHSIG
    except OSError:
        pass
    os.setpgrp()  # its own process group: stopping it stops the Blenders it started too


class Farm:
    """A Manager and Workers under `root` (their databases, logs and configuration), with
    `shared` as the farm's shared storage. Stop it with stop(), or use it as a context manager."""

    def __init__(self, root: Path, binaries: Path, blender: list[str], env: dict | None = None,
                 time_limit_s: float = 1800.0) -> None:
        self.root, self.binaries, self.env = Path(root), binaries, dict(env or {})
        self.shared = self.root / "shared"
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.deadline = time.monotonic() + time_limit_s
        self.manager: subprocess.Popen | None = None
        self.workers: dict[str, subprocess.Popen] = {}
        self._bin = self.root / "bin"
        self._bin.mkdir(parents=True, exist_ok=True)
        self.shared.mkdir(parents=True, exist_ok=True)
        wrapper = self._bin / "blender"  # what a Worker finds on PATH
        wrapper.write_text("#!/bin/sh\nexec " + " ".join(f"'{a}'" for a in blender) + ' "$@"\n')
        wrapper.chmod(0o755)

    def __enter__(self) -> Farm:
        return self

    def __exit__(self, *exc) -> None:
        self.stop()

    # -- processes -------------------------------------------------------------------------------
    def start_manager(self) -> None:
        home = self.root / "manager"
        (home / "scripts").mkdir(parents=True, exist_ok=True)
        for script in JOB_TYPES.glob("*.js"):  # custom job types live beside the executable
            shutil.copy2(script, home / "scripts" / script.name)
        exe = home / "flamenco-manager"
        if not exe.exists():
            shutil.copy2(self.binaries / "flamenco-manager", exe)
        (home / "flamenco-manager.yaml").write_text(json.dumps({
            "_meta": {"version": 3}, "manager_name": "voxel-planets-test-farm",
            "database": str(home / "flamenco-manager.sqlite"), "listen": f"127.0.0.1:{self.port}",
            "autodiscoverable": False, "local_manager_storage_path": str(home / "storage"),
            "shared_storage_path": str(self.shared), "shaman": {"enabled": False},
            "task_timeout": "10m0s", "worker_timeout": "1m0s",
            "variables": {"blender": {"values": [{"platform": "linux", "value": "blender"}]},
                          "blenderArgs": {"values": [{"platform": "all", "value": "-b -y"}]}},
        }, indent=1))  # YAML is a superset of JSON
        self.manager = self._spawn([str(exe)], home, "manager.log")
        self._wait_until(lambda: self._get("/api/v3/version") is not None, 60, "the Manager to answer")

    def start_worker(self, name: str) -> None:
        home = self.root / "workers" / name
        home.mkdir(parents=True, exist_ok=True)
        (home / "flamenco-worker.yaml").write_text(json.dumps({
            "manager_url": self.url + "/", "task_types": ["blender", "ffmpeg", "file-management", "misc"],
            "worker_name": name}))
        # Its credentials and database live under the XDG folders: each Worker its own, none in the user's.
        env = {"XDG_CONFIG_HOME": str(home / "config"), "XDG_DATA_HOME": str(home / "data"),
               "XDG_STATE_HOME": str(home / "state"), "BLENDER_USER_RESOURCES": str(home / "blender-user")}
        self.workers[name] = self._spawn([str(self.binaries / "flamenco-worker")], home, "worker.log", env)

    def kill_worker(self, name: str, sig: int = signal.SIGTERM) -> None:
        """Stop one Worker and the Blender it runs. SIGTERM: it signs off (the Manager requeues its
        task) and stops its Blender; SIGKILL: as a machine that dies, with no word to the Manager."""
        proc = self.workers.pop(name)
        if sig == signal.SIGTERM:
            proc.send_signal(sig)
            try:
                proc.wait(30)
            except subprocess.TimeoutExpired:
                pass
        _kill_group(proc, signal.SIGKILL)  # whatever of it, or of its Blender, is left

    def stop(self) -> None:
        for name in list(self.workers):
            self.kill_worker(name)
        if self.manager is not None:
            self.manager.terminate()
            try:
                self.manager.wait(30)
            except subprocess.TimeoutExpired:
                _kill_group(self.manager, signal.SIGKILL)
            self.manager = None

    def _spawn(self, cmd, cwd: Path, log: str, env: dict | None = None) -> subprocess.Popen:
        full = {**os.environ, **self.env, **(env or {}), "PATH": f"{self._bin}:{os.environ.get('PATH', '')}"}
        out = open(cwd / log, "ab")  # noqa: SIM115 - closed with the process
        try:
            return subprocess.Popen(cmd, cwd=cwd, env=full, stdout=out, stderr=subprocess.STDOUT,
                                    preexec_fn=_die_with_parent)
        finally:
            out.close()

    # -- the REST API ----------------------------------------------------------------------------
    def _get(self, path: str):
        try:
            with urllib.request.urlopen(self.url + path, timeout=10) as r:
                return json.loads(r.read() or b"null")
        except (urllib.error.URLError, ConnectionError, TimeoutError):
            return None

    def _post(self, path: str, body: dict):
        request = urllib.request.Request(self.url + path, data=json.dumps(body).encode(), method="POST",
                                         headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(request, timeout=30) as r:
                return json.loads(r.read() or b"null")
        except urllib.error.HTTPError as exc:
            raise RuntimeError(f"POST {path}: {exc.code} {exc.read().decode(errors='replace')}") from None

    def workers_awake(self) -> list[str]:
        listed = self._get("/api/v3/worker-mgt/workers") or {}
        return [w["name"] for w in listed.get("workers", []) if w.get("status") == "awake"]

    def wait_for_workers(self, count: int, timeout_s: float = 120.0) -> None:
        self._wait_until(lambda: len(self.workers_awake()) >= count, timeout_s, f"{count} awake Workers")

    def submit(self, job_type: str, name: str, settings: dict) -> str:
        job = self._post("/api/v3/jobs", {"name": name, "type": job_type, "priority": 50,
                                           "submitter_platform": "linux", "settings": settings, "metadata": {}})
        return job["id"]

    def job(self, job_id: str) -> dict:
        return self._get(f"/api/v3/jobs/{job_id}") or {}

    def tasks(self, job_id: str) -> list[dict]:
        return (self._get(f"/api/v3/jobs/{job_id}/tasks") or {}).get("tasks", [])

    def wait_for_job(self, job_id: str, timeout_s: float = 900.0, status: str = "completed",
                     poll_s: float = 1.0) -> dict:
        def done():
            state = self.job(job_id).get("status")
            if state in ("failed", "canceled") and state != status:
                raise RuntimeError(f"job {job_id} {state}: {self.logs()}")
            return state == status

        self._wait_until(done, timeout_s, f"job {job_id} to be {status}", poll_s)
        return self.job(job_id)

    def task_log(self, task_id: str) -> str:
        """What a task's Worker sent the Manager of its output (its log in the Manager's storage)."""
        return "".join(p.read_text(errors="replace")
                       for p in (self.root / "manager" / "storage").rglob(f"task-{task_id}.txt"))

    def logs(self, tail: int = 3000) -> str:
        """The end of every log of this farm, for a failure message."""
        parts = []
        for log in sorted(self.root.rglob("*.log")):
            parts.append(f"--- {log.relative_to(self.root)}\n{log.read_text(errors='replace')[-tail:]}")
        return "\n".join(parts)

    def _wait_until(self, ready, timeout_s: float, what: str, poll_s: float = 0.25) -> None:
        until = min(time.monotonic() + timeout_s, self.deadline)
        while time.monotonic() < until:
            if ready():
                return
            if self.manager is not None and self.manager.poll() is not None:
                raise RuntimeError(f"the Manager exited ({self.manager.returncode}): {self.logs()}")
            time.sleep(poll_s)
        raise TimeoutError(f"waited {timeout_s:.0f} s for {what}: {self.logs()}")


def _kill_group(proc: subprocess.Popen, sig: int) -> None:
    try:
        os.killpg(proc.pid, sig)
    except (ProcessLookupError, PermissionError):
        pass
    try:
        proc.wait(10)
    except subprocess.TimeoutExpired:
        pass


def standin_command(python: str | None = None) -> list[str]:
    """The `blender` a test farm's Workers run: the stand-in over the bpy module."""
    return [python or sys.executable, str(STANDIN)]


if __name__ == "__main__":
    if sys.argv[1:] == ["build"]:
        print(build())
    else:
        raise SystemExit(__doc__)
