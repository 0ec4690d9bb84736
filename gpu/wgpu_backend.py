"""The wgpu backend: the pass pipeline (compute_passes.py) and its shaders on WebGPU (Metal on macOS, Vulkan or D3D12
elsewhere), through the moderngl-shaped context of gpu/wgpu_context.py. Where GL 4.3 compute is
missing (every Mac) this keeps generation on the GPU. Its output agrees with the GL backend's to float
rounding: WebGPU compilers may fuse a multiply and an add, and without doubles (Metal) the planet-scale
distances are float-float (float_float.glsl)."""

from __future__ import annotations

from .compute_passes import ComputePasses
from .wgpu_context import WgpuContext


class WgpuBackend(ComputePasses):
    cache_family = "wgpu"  # equal to the others' only to float rounding: its own disk cache entries

    def __init__(self, power_preference: str = "high-performance", f64: bool = True, **options):
        ctx = WgpuContext(power_preference, f64)
        try:
            super().__init__(ctx, **options)
        except Exception:
            ctx.release()
            raise
        self.name = ctx.name
