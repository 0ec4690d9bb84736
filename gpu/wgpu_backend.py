"""The wgpu backend: GlBackend's passes and shaders on WebGPU (Metal on macOS, Vulkan or D3D12
elsewhere), through the moderngl-shaped context of gpu/wgpu_context.py. Where GL 4.3 compute is
missing (every Mac) this keeps generation on the GPU; its output is the GL backend's, bit for bit."""

from __future__ import annotations

from .gl_backend import GlBackend
from .wgpu_context import WgpuContext


class WgpuBackend(GlBackend):
    def __init__(self, power_preference: str = "high-performance", **options):
        ctx = WgpuContext(power_preference)
        try:
            super().__init__(ctx=ctx, **options)
        except Exception:
            ctx.release()
            raise
        self.name = ctx.name
