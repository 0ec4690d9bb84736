"""How the generator batches work, validated against a memory cap before anything is allocated."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .compute_passes import INITIAL_TRIANGLES_PER_CHUNK, INITIAL_VERTICES_PER_CHUNK, SCRATCH_BYTES_PER_CHUNK
from .layout import FLOATS_PER_VERTEX

BYTES_PER_CHUNK = (
    SCRATCH_BYTES_PER_CHUNK
    + INITIAL_VERTICES_PER_CHUNK * FLOATS_PER_VERTEX * 4
    + INITIAL_TRIANGLES_PER_CHUNK * 12
)


@dataclass(frozen=True)
class GeneratorSettings:
    batch_chunks: int = 64  # chunks per dispatch: one sync and one readback each
    memory_cap_mb: float = 1024.0  # GPU memory one batch may take

    def __post_init__(self) -> None:
        if not isinstance(self.batch_chunks, int) or isinstance(self.batch_chunks, bool):
            raise ValueError(f"generator.batch_chunks must be an integer, got {self.batch_chunks!r}")
        if not 1 <= self.batch_chunks <= 1024:
            raise ValueError(f"generator.batch_chunks must be between 1 and 1024, got {self.batch_chunks}")
        if not isinstance(self.memory_cap_mb, (int, float)) or not math.isfinite(self.memory_cap_mb) \
                or self.memory_cap_mb <= 0:
            raise ValueError(f"generator.memory_cap_mb must be a positive number, got {self.memory_cap_mb!r}")
        if self.batch_bytes > self.memory_cap_mb * 2**20:
            raise ValueError(
                f"generator.batch_chunks {self.batch_chunks} needs {self.batch_bytes / 2**20:.0f} MB per batch, "
                f"over generator.memory_cap_mb {self.memory_cap_mb:g}"
            )

    @property
    def batch_bytes(self) -> int:
        return self.batch_chunks * BYTES_PER_CHUNK
