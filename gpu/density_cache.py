"""The density grids of recent chunks, kept on the GPU: a chunk rebuilt for new transition faces, or
shown again, skips its density pass. A mixin of the pass pipeline (compute_passes.ComputePasses, which the
WebGPU backend shares), whose context and buffers it uses."""

from __future__ import annotations

from collections.abc import Sequence

from ..core.chunks import ChunkKey
from .layout import GRID_POINTS

# Recently generated chunks whose density grids are kept on the GPU (27 KB each, 112 MB in all): about
# twice the default plan, since its coarse chunks stay for long and are rebuilt as finer cubes pass.
DENSITY_CACHE_CHUNKS = 4096
DENSITY_CACHE_PAGE = 256  # slots per cache buffer (7 MB)


class DensityCache:
    """Expects of its class: ctx, _buffers, _barrier(), and _cached / _cache_capacity (set up in its
    __init__): (settings id, key, edit digest) -> slot, least recent first, and how many slots."""

    def _cache_page(self, slot: int):
        """The cache buffer holding `slot`, and the slot's byte offset in it. Pages are allocated as the
        cache fills: one 112 MB allocation would hold the GIL for tens of milliseconds."""
        page, index = divmod(slot, DENSITY_CACHE_PAGE)
        name = f"density_cache_{page}"
        if name not in self._buffers:
            self._buffers[name] = self.ctx.buffer(reserve=DENSITY_CACHE_PAGE * GRID_POINTS * 4)
        return self._buffers[name], index * GRID_POINTS * 4

    def _exchange_cache(self, keys: Sequence[tuple[int, ChunkKey, bytes]], missing: int) -> None:
        """Copy cached grids into the batch after its first `missing` chunks, then keep the new ones."""
        size = GRID_POINTS * 4
        density = self._buffers["density"]
        for i, key in enumerate(keys[missing:], start=missing):
            cache, offset = self._cache_page(self._cached[key])
            self.ctx.copy_buffer(density, cache, size, read_offset=offset, write_offset=i * size)
            self._cached.move_to_end(key)
        if missing:
            self._barrier()  # the density pass has written the grids about to be copied
        for i, key in enumerate(keys[:missing]):
            if key in self._cached:  # the same key twice in one batch
                continue
            if not self._cache_capacity:
                break
            if len(self._cached) < self._cache_capacity:
                slot = len(self._cached)
            else:
                _, slot = self._cached.popitem(last=False)
            self._cached[key] = slot
            cache, offset = self._cache_page(slot)
            self.ctx.copy_buffer(cache, density, size, read_offset=i * size, write_offset=offset)
