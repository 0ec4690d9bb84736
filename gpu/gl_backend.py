"""The OpenGL backend: the pass pipeline (compute_passes.py) on the standalone EGL context of
gl_context.py, the one the generator thread owns."""

from __future__ import annotations

from .compute_passes import ComputePasses
from .gl_context import GlUnavailable, create_context

__all__ = ["GlBackend", "GlUnavailable"]


class GlBackend(ComputePasses):
    cache_family = "exact"  # its meshes equal the numpy reference's bit for bit

    def __init__(self, **options):
        super().__init__(create_context(), **options)
        self.name = f"OpenGL, {self.name}"  # the panel: "GPU: OpenGL, ..."
