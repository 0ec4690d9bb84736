"""Generated chunk meshes kept on disk, so a frame, a process or another machine sharing the folder
reads what was made before instead of generating it again. Pure Python and numpy (no bpy).

An entry is one file per chunk, named by a digest of everything that decides its mesh: the
generator's own source (GENERATOR_VERSION), the backend family (the OpenGL and numpy backends agree
bit for bit; WebGPU's only to float rounding, so its meshes are kept apart), the planet's settings
with its edits, the chunk key and its transition mask. Many processes may read and write one folder
at once (a farm's shared storage): a file is written beside its final name and renamed into place,
so a reader sees a whole file or none, and two writers of one chunk write the same bytes. A file that
is short, damaged or from another format is ignored and replaced. A folder that cannot be written
(full, read-only) leaves generation as it was, with one message in `problem`.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import struct
import threading
import time
import uuid
import zlib
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ..core.chunks import ChunkKey
from ..core.edits import Edits
from ..core.settings import PlanetSettings
from .mesh import ChunkMesh

FORMAT = 2  # of the file layout below; a change makes every older entry a miss
MAGIC = b"VPCM"
# magic, format, entry digest (16 bytes), key (4 x int64), voxel size, transitions, coarse vertices,
# vertex count, triangle count, regular edge count (-1: none)
HEADER = struct.Struct("<4sI16s4qdIIIIi")
CHECKSUM_BYTES = 4  # CRC-32 of everything before it: catches a torn or damaged file, at memory speed
SUFFIX = ".chunk"
DEFAULT_CAP_BYTES = 2 << 30
EVICT_TO = 0.9  # of the cap, once over it: eviction runs now and then, not at every write
RESCAN_WRITES = 512  # writes between re-reading the folder's size (other processes write to it too)
STALE_TEMP_S = 3600.0  # a half-written file this old belongs to a process that died: removed by trim
# A hit marks its entry used (its mtime: eviction goes oldest first) only where the mark is older than
# this: least recently used to within minutes, without a write to the folder for every chunk read.
TOUCH_AFTER_S = 600.0


def _source_digest() -> str:
    """A digest of the generator's source: the gpu and core packages with their shaders. Any change to
    the code that makes meshes makes every entry written before it a miss."""
    root = Path(__file__).resolve().parent
    h = hashlib.blake2b(digest_size=16)
    for folder in (root, root.parent / "core"):
        for path in sorted(folder.rglob("*")):
            if path.suffix in (".py", ".glsl", ".comp") and path.is_file():
                h.update(path.relative_to(folder).as_posix().encode())
                h.update(path.read_bytes())
    return h.hexdigest()


GENERATOR_VERSION = f"{FORMAT}-{_source_digest()}"


def settings_token(value) -> str:
    """A canonical text of a settings value: every field by name, floats exactly (repr round-trips),
    edits by the digest of their rows."""
    if isinstance(value, Edits):
        return f"Edits({value.digest})"
    if dataclasses.is_dataclass(value):
        inner = ",".join(f"{f.name}={settings_token(getattr(value, f.name))}" for f in dataclasses.fields(value))
        return f"{type(value).__name__}({inner})"
    if isinstance(value, (tuple, list)):
        return "(" + ",".join(settings_token(v) for v in value) + ")"
    return repr(value)


class ChunkCache:
    """One cache folder, as one process uses it. Thread-safe (the generator thread reads and writes, the
    interface asks for its size)."""

    def __init__(self, folder, cap_bytes: int = DEFAULT_CAP_BYTES) -> None:
        if cap_bytes <= 0:
            raise ValueError(f"Cache Size must be > 0, got {cap_bytes / 2**30:g} GB")
        self.folder = Path(folder)
        self.cap_bytes = int(cap_bytes)
        self.problem: str | None = None  # why entries are not written
        self.problem_shown = False  # whether the interface has told the artist (once is enough)
        self.hits = self.misses = self.writes = self.damaged = 0
        self._lock = threading.Lock()
        self._size: int | None = None  # bytes in the folder, as last scanned plus what this process wrote
        self._writes_since_scan = 0
        self._root = str(self.folder)
        self._planet_hashes: dict[int, tuple[PlanetSettings, object]] = {}

    # -- names ---------------------------------------------------------------------------------------
    def entry_digest(self, planet: PlanetSettings, key: ChunkKey, mask: int, family: str) -> bytes:
        h = self._planet_hash(planet).copy()
        h.update(f"|{family}|{key[0]},{key[1]},{key[2]},{key[3]}|{mask}".encode())
        return h.digest()

    def _planet_hash(self, planet: PlanetSettings):
        """The digest state after the generator's version and the planet's settings, made once per
        settings object (the rest of a name is a few bytes more)."""
        cached = self._planet_hashes.get(id(planet))
        if cached is None or cached[0] is not planet:
            token = f"{GENERATOR_VERSION}|{settings_token(planet)}".encode()
            cached = (planet, hashlib.blake2b(token, digest_size=16))
            if len(self._planet_hashes) > 64:
                self._planet_hashes.clear()
            self._planet_hashes[id(planet)] = cached
        return cached[1]

    def path_for(self, digest: bytes) -> Path:
        return Path(self._path(digest))

    def _path(self, digest: bytes) -> str:
        name = digest.hex()
        return f"{self._root}/{name[:2]}/{name}{SUFFIX}"

    # -- reading -------------------------------------------------------------------------------------
    def read(self, planet: PlanetSettings, keys: Sequence[ChunkKey], masks: Sequence[int],
             family: str) -> list[ChunkMesh | None]:
        """The cached mesh of each key (with its mask), or None where there is none to trust."""
        out = []
        now = time.time()
        for key, mask in zip(keys, masks):
            digest = self.entry_digest(planet, key, mask, family)
            out.append(self._read_one(self._path(digest), digest, key, mask, planet.voxel_size, now))
        found = sum(m is not None for m in out)
        with self._lock:
            self.hits += found
            self.misses += len(out) - found
        return out

    def _read_one(self, path: str, digest: bytes, key, mask: int, voxel_size: float,
                  now: float) -> ChunkMesh | None:
        try:
            fd = os.open(path, os.O_RDONLY)
        except OSError:  # not there (the usual miss), or unreadable: generate it
            return None
        try:
            st = os.fstat(fd)
            data = bytearray(st.st_size)
            got = os.readv(fd, [data])
        except OSError:
            return None
        finally:
            os.close(fd)
        mesh = decode(data, digest, key, mask, voxel_size) if got == len(data) else None
        if mesh is None:
            with self._lock:
                self.damaged += 1
            _remove(path)  # rewritten once generated
            return None
        if now - st.st_mtime > TOUCH_AFTER_S:
            try:
                os.utime(path)  # used again: evicted after the others
            except OSError:
                pass
        return mesh

    # -- writing -------------------------------------------------------------------------------------
    def write(self, planet: PlanetSettings, meshes: Sequence[ChunkMesh], family: str) -> None:
        """Keep these meshes (each made with its own transition mask). Never raises: a folder that
        cannot be written sets `problem` and the cache stops writing."""
        if self.problem is not None:
            return
        written = 0
        try:
            for mesh in meshes:
                digest = self.entry_digest(planet, mesh.key, mesh.transitions, family)
                written += _write_atomic(Path(self._path(digest)), encode(mesh, digest))
        except OSError as exc:
            self.problem = f"Chunk cache not written ({self.folder}): {exc.strerror or exc}; generating instead"
        with self._lock:
            self.writes += len(meshes) if self.problem is None else 0
            if self._size is not None:
                self._size += written
            self._writes_since_scan += len(meshes)
            over = self._size is None or self._size > self.cap_bytes or self._writes_since_scan >= RESCAN_WRITES
        if over and written:
            self.trim()

    def trim(self) -> int:
        """Bring the folder under its cap: least recently used entries go first, down to EVICT_TO of
        the cap. Returns the bytes it holds after."""
        entries = self._entries()
        total = sum(size for _, size, _ in entries)
        if total > self.cap_bytes:
            entries.sort(key=lambda e: e[2])  # oldest use first
            goal = self.cap_bytes * EVICT_TO
            for path, size, _ in entries:
                if total <= goal:
                    break
                if _remove(path):
                    total -= size
        with self._lock:
            self._size, self._writes_since_scan = total, 0
        return total

    def size_bytes(self) -> int:
        """Bytes of entries in the folder now (a scan)."""
        total = sum(size for _, size, _ in self._entries())
        with self._lock:
            self._size = total
        return total

    def clear(self) -> int:
        """Remove every entry; returns how many went."""
        removed = sum(_remove(path) for path, _, _ in self._entries())
        with self._lock:
            self._size = 0
        return removed

    def _entries(self) -> list[tuple[Path, int, float]]:
        out = []
        try:
            buckets = [d for d in os.scandir(self.folder) if d.is_dir() and len(d.name) == 2]
        except OSError:
            return out
        stale = time.time() - STALE_TEMP_S
        for bucket in buckets:
            try:
                for entry in os.scandir(bucket.path):
                    try:
                        st = entry.stat()
                    except OSError:
                        continue  # removed meanwhile by another process
                    if entry.name.endswith(SUFFIX):
                        out.append((Path(entry.path), st.st_size, st.st_mtime))
                    elif entry.name.endswith(".tmp") and st.st_mtime < stale:
                        _remove(Path(entry.path))
            except OSError:
                continue
        return out


def entry_ok(path) -> bool:
    """Whether the file at `path` is a whole entry of this format under its own name (its checksum
    right), whatever chunk it holds."""
    try:
        data = Path(path).read_bytes()
    except OSError:
        return False
    if len(data) < HEADER.size + CHECKSUM_BYTES:
        return False
    magic, fmt, stored, *rest = HEADER.unpack_from(data)
    vertices, triangles, edges = rest[7:10]
    return (magic == MAGIC and fmt == FORMAT and stored.hex() == Path(path).stem
            and len(data) == _entry_bytes(vertices, triangles, edges)
            and _checksum(memoryview(data)[:-CHECKSUM_BYTES]) == data[-CHECKSUM_BYTES:])


def encode(mesh: ChunkMesh, digest: bytes) -> bytes:
    edges = mesh.regular_edges
    header = HEADER.pack(MAGIC, FORMAT, digest, *(int(k) for k in mesh.key), float(mesh.voxel_size),
                         int(mesh.transitions), int(mesh.coarse_vertices), mesh.vertex_count, mesh.triangle_count,
                         -1 if edges is None else len(edges))
    parts = [header, np.ascontiguousarray(mesh.positions, dtype="<f4").tobytes(),
             np.ascontiguousarray(mesh.normals, dtype="<f4").tobytes(),
             np.ascontiguousarray(mesh.triangles, dtype="<u4").tobytes()]
    if edges is not None:
        parts.append(np.ascontiguousarray(edges, dtype="<u4").tobytes())
    body = b"".join(parts)
    return body + _checksum(body)


def decode(data: bytearray, digest: bytes, key, mask: int, voxel_size: float) -> ChunkMesh | None:
    """The mesh in `data`, or None unless it is a whole entry of this format for exactly this chunk.
    Its arrays are views of `data`."""
    if len(data) < HEADER.size + CHECKSUM_BYTES:
        return None
    magic, fmt, stored, k0, k1, k2, k3, size, transitions, coarse, vertices, triangles, edges = \
        HEADER.unpack_from(data)
    if (magic != MAGIC or fmt != FORMAT or stored != digest
            or len(data) != _entry_bytes(vertices, triangles, edges)
            or (k0, k1, k2, k3) != tuple(key) or transitions != mask or size != voxel_size):
        return None
    if _checksum(memoryview(data)[:-CHECKSUM_BYTES]) != data[-CHECKSUM_BYTES:]:
        return None
    at = HEADER.size
    floats = np.frombuffer(data, np.float32, 6 * vertices, at).reshape(2, vertices, 3)  # positions, normals
    at += 24 * vertices
    tris = np.frombuffer(data, np.uint32, 3 * triangles, at).reshape(triangles, 3)
    regular = np.frombuffer(data, np.uint32, edges, at + 12 * triangles) if edges >= 0 else None
    return ChunkMesh((k0, k1, k2, k3), voxel_size, floats[0], floats[1], tris, transitions, coarse, regular)


def _entry_bytes(vertices: int, triangles: int, edges: int) -> int:
    """The length of a whole entry: header, positions and normals, triangles, regular edges, checksum."""
    return HEADER.size + 4 * (6 * vertices + 3 * triangles + max(edges, 0)) + CHECKSUM_BYTES


def _checksum(body) -> bytes:
    return zlib.crc32(body).to_bytes(4, "little")


def _write_atomic(path: Path, data: bytes) -> int:
    """Write `data` to `path` through a file of its own beside it, renamed into place: readers see the
    old file, the new one or none, never a part. Returns the bytes written."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.{uuid.uuid4().hex[:8]}.tmp")
    try:
        with open(tmp, "wb") as f:
            f.write(data)
        os.replace(tmp, path)
    except BaseException:
        _remove(tmp)
        raise
    return len(data)


def _remove(path) -> bool:
    try:
        os.remove(path)
        return True
    except OSError:
        return False
