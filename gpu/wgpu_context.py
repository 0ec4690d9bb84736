"""A compute context over wgpu (WebGPU on Metal, Vulkan or D3D12) with the part of moderngl's interface
GlBackend uses: buffers that bind to numbered slots, programs with named uint uniforms, dispatches,
indirect dispatches, buffer copies and reads. GlBackend then runs its passes unchanged on it; the
shaders go through gpu/naga_source.py.

WebGPU differs from GL in ways this hides:
- Commands are recorded and submitted on the first read or write after them; each dispatch is a compute
  pass of its own, so every dispatch sees the writes of the ones before (GL's memory barrier).
- Uniform values are per dispatch: each dispatch's PassUniforms go to their own slot of a ring buffer,
  bound with a dynamic offset, and the ring is uploaded before the commands that read it.
- A buffer cannot be an indirect-dispatch argument and a writable storage buffer in one dispatch, so the
  arguments are copied out of it first.
- Bind groups (which buffers a pass sees) are made from the buffers bound at dispatch, cached by identity.
Every method must run on one thread, the generator's (gpu/worker.py), as with the GL context.
"""

from __future__ import annotations

import numpy as np

from .naga_source import PASS_GROUP, STORAGE_GROUP, UNIFORM_GROUP, NagaShader, naga_glsl
from .shader_constants import shader_constants

UNIFORM_SLOT = 256  # bytes per dispatch's PassUniforms: WebGPU's largest dynamic-offset alignment
RING_SLOTS = 256  # dispatches between two submits at most (a batch records about twenty)
INDIRECT_SLOT = 16
# naga turns GLSL's barrier() (the transition passes' prefix sums) into a barrier that asks for these.
REQUIRED_FEATURES = ("subgroup", "subgroup-barrier")
# Doubles, where the GPU has them (not Metal): the planet-scale distances in double as on GL; without,
# the shaders compute them in float-float (NO_F64, float_float.glsl).
F64_FEATURE = "shader-f64"
BIND_GROUP_CACHE = 512
# Which adapter to take when several have what the passes need: a discrete GPU before an integrated
# one, a CPU rasteriser (lavapipe) last.
ADAPTER_ORDER = {"DiscreteGPU": 0, "IntegratedGPU": 1, "VirtualGPU": 2, "Unknown": 3, "CPU": 4}


class WgpuUnavailable(RuntimeError):
    """No wgpu adapter with what the passes need; the message is the one-line reason for the panel."""


def request_device(power_preference: str = "high-performance", f64: bool = True):
    """(adapter, device, whether it has doubles) for the passes, or WgpuUnavailable saying why not.
    f64=False leaves doubles off where the adapter has them (tests run the Metal variant that way)."""
    try:
        import wgpu
    except Exception as exc:  # noqa: BLE001 - no wheel for this platform, or its library fails to load
        raise WgpuUnavailable(f"wgpu not available ({exc})") from exc
    adapters = _adapters(wgpu, power_preference)
    if not adapters:
        raise WgpuUnavailable("no WebGPU adapter")
    fit = [a for a in adapters if all(f in a.features for f in REQUIRED_FEATURES)]
    if not fit:
        best = adapters[0]
        missing = [f for f in REQUIRED_FEATURES if f not in best.features]
        raise WgpuUnavailable(f"{adapter_name(best)} lacks {', '.join(missing)}")
    adapter = fit[0]
    limits = adapter.limits
    with_f64 = f64 and F64_FEATURE in adapter.features
    features = [*REQUIRED_FEATURES, *([F64_FEATURE] if with_f64 else [])]
    wanted = {name: limits[name] for name in (
        "max-storage-buffers-per-shader-stage", "max-storage-buffer-binding-size", "max-buffer-size",
        "max-uniform-buffer-binding-size", "max-compute-workgroups-per-dimension",
        "max-uniform-buffers-per-shader-stage") if name in limits}
    try:
        device = adapter.request_device_sync(required_features=features, required_limits=wanted)
    except Exception as exc:  # noqa: BLE001 - a driver refusing the device: the CPU fallback says so
        raise WgpuUnavailable(f"{adapter_name(adapter)}: {str(exc).strip().splitlines()[0]}") from exc
    return adapter, device, with_f64


def _adapters(wgpu, power_preference: str) -> list:
    """Every adapter wgpu finds, best first (ADAPTER_ORDER); or the one it recommends."""
    try:
        adapters = list(wgpu.gpu.enumerate_adapters_sync())
    except Exception:  # noqa: BLE001 - enumeration is wgpu-py's own: fall back to the standard request
        adapters = []
    if not adapters:
        try:
            adapter = wgpu.gpu.request_adapter_sync(power_preference=power_preference)
        except Exception as exc:  # noqa: BLE001 - no adapter at all: the CPU fallback says so
            text = str(exc).strip()
            reason = text.splitlines()[0] if text else type(exc).__name__
            raise WgpuUnavailable(f"no WebGPU adapter ({reason})") from exc
        adapters = [adapter] if adapter is not None else []
    return sorted(adapters, key=lambda a: ADAPTER_ORDER.get(a.info.get("adapter_type"), 3))


def adapter_name(adapter) -> str:
    """The backend and the device, e.g. "Metal, Apple M2" or "Vulkan, llvmpipe (LLVM 15.0.6, 256 bits)"."""
    info = adapter.info
    return f"{info.get('backend_type', 'WebGPU')}, {info.get('device') or info.get('description') or 'unknown'}"


class WgpuContext:
    def __init__(self, power_preference: str = "high-performance", f64: bool = True):
        # WgpuUnavailable without wgpu or a fit adapter
        self.adapter, self.device, self.f64 = request_device(power_preference, f64)
        import wgpu

        self._wgpu = wgpu
        self.name = adapter_name(self.adapter)
        self.info = {"GL_RENDERER": self.name, "CPU_DEVICE": self.adapter.info.get("adapter_type") == "CPU",
                     "GL_MAX_UNIFORM_BLOCK_SIZE": self.device.limits["max-uniform-buffer-binding-size"]}
        self.storage_slots: dict[int, WgpuBuffer] = {}
        self.uniform_slots: dict[int, WgpuBuffer] = {}
        self._encoder = None
        self._doomed: list = []
        self._ring = self.device.create_buffer(size=UNIFORM_SLOT * RING_SLOTS,
                                               usage=wgpu.BufferUsage.UNIFORM | wgpu.BufferUsage.COPY_DST)
        self._ring_data = bytearray(UNIFORM_SLOT * RING_SLOTS)
        self._ring_used = 0
        self._indirect = self.device.create_buffer(size=INDIRECT_SLOT * RING_SLOTS,
                                                   usage=wgpu.BufferUsage.INDIRECT | wgpu.BufferUsage.COPY_DST)
        self._indirect_used = 0
        self._placeholder = self.buffer(reserve=256)  # bound where a pass declares a block it never reads
        self._bind_groups: dict[tuple, object] = {}

    # -- moderngl's surface ----------------------------------------------------------------------
    def __enter__(self):
        return self

    def __exit__(self, *exc) -> None:
        return None

    def buffer(self, data: bytes | None = None, reserve: int = 0) -> WgpuBuffer:
        size = len(data) if data is not None else reserve
        buf = WgpuBuffer(self, max(16, -(-size // 16) * 16))
        if data is not None:
            buf.write(data)
        return buf

    def compute_shader(self, source: str) -> WgpuProgram:
        return WgpuProgram(self, naga_glsl(source, shader_constants(), f64=self.f64))

    def copy_buffer(self, dst: WgpuBuffer, src: WgpuBuffer, size: int = -1, read_offset: int = 0,
                    write_offset: int = 0) -> None:
        size = src.size - read_offset if size < 0 else size
        self._recording().copy_buffer_to_buffer(src.raw, read_offset, dst.raw, write_offset, size)

    def memory_barrier(self) -> None:
        """Nothing to do: every dispatch is a compute pass of its own, which WebGPU orders."""

    def finish(self) -> None:
        """Submit what is recorded and wait for it (the GIL is released while wgpu waits)."""
        self.flush()
        self.device.queue.on_submitted_work_done_sync()

    def release(self) -> None:
        self.flush()
        self._bind_groups.clear()
        self.storage_slots.clear()
        self.uniform_slots.clear()
        self.device.destroy()

    # -- recording -------------------------------------------------------------------------------
    def _recording(self):
        if self._encoder is None:
            self._encoder = self.device.create_command_encoder()
        return self._encoder

    def flush(self) -> None:
        """Upload the dispatches' uniforms, submit the recorded commands, free what waited on them."""
        if self._encoder is None:
            return
        if self._ring_used:
            self.device.queue.write_buffer(self._ring, 0, bytes(self._ring_data[: self._ring_used]))
        self.device.queue.submit([self._encoder.finish()])
        self._encoder = None
        self._ring_used = self._indirect_used = 0
        for raw in self._doomed:
            raw.destroy()
        self._doomed.clear()

    def _bind_group(self, layout, group: int, entries: tuple):
        key = (id(layout), group, entries)
        bind_group = self._bind_groups.get(key)
        if bind_group is None:
            if len(self._bind_groups) >= BIND_GROUP_CACHE:
                self._bind_groups.clear()
            bind_group = self.device.create_bind_group(layout=layout, entries=[
                {"binding": b, "resource": {"buffer": buf.raw, "offset": 0, "size": buf.size}} for b, buf in entries])
            self._bind_groups[key] = bind_group
        return bind_group

    def dispatch(self, program: WgpuProgram, groups: tuple[int, int, int] | None,
                 indirect: tuple[WgpuBuffer, int] | None = None) -> None:
        full = self._ring_used + UNIFORM_SLOT > len(self._ring_data)
        if full or self._indirect_used + INDIRECT_SLOT > self._indirect.size:
            self.flush()
        encoder = self._recording()
        if indirect is not None:
            source, offset = indirect
            at = self._indirect_used
            encoder.copy_buffer_to_buffer(source.raw, offset, self._indirect, at, 12)
            self._indirect_used += INDIRECT_SLOT
        uniform_offset = self._ring_used
        if program.shader.uniforms:
            values = np.array([program.values.get(name, 0) for name in program.shader.uniforms], dtype="<u4")
            self._ring_data[uniform_offset : uniform_offset + values.nbytes] = values.tobytes()
            self._ring_used += UNIFORM_SLOT
        compute = encoder.begin_compute_pass()
        compute.set_pipeline(program.pipeline)
        for group, layout in enumerate(program.layouts):
            if group == PASS_GROUP:
                if program.shader.uniforms:
                    compute.set_bind_group(group, program.pass_bind_group, [uniform_offset], 0, 1)
                continue
            slots = self.storage_slots if group == STORAGE_GROUP else self.uniform_slots
            entries = tuple((b, slots.get(b, self._placeholder)) for b in program.slots[group])
            if entries:
                compute.set_bind_group(group, self._bind_group(layout, group, entries), [], 0, 0)
        if indirect is not None:
            compute.dispatch_workgroups_indirect(self._indirect, at)
        else:
            compute.dispatch_workgroups(*groups)
        compute.end()


class WgpuBuffer:
    def __init__(self, ctx: WgpuContext, size: int):
        usage = ctx._wgpu.BufferUsage
        self.ctx, self.size = ctx, size
        self.raw = ctx.device.create_buffer(size=size, usage=usage.STORAGE | usage.UNIFORM | usage.COPY_SRC
                                            | usage.COPY_DST)

    def write(self, data: bytes, offset: int = 0) -> None:
        data = bytes(data)
        if len(data) % 4:
            data += bytes(4 - len(data) % 4)
        self.ctx.flush()  # recorded commands read what the buffer holds now
        self.ctx.device.queue.write_buffer(self.raw, offset, data)

    def clear(self, size: int = -1, offset: int = 0) -> None:
        """Zeros over `size` bytes from `offset` (multiples of 4), after what is recorded (moderngl's clear)."""
        size = self.size - offset if size < 0 else size
        self.ctx._recording().clear_buffer(self.raw, offset, size)

    def read(self, size: int = -1, offset: int = 0) -> bytes:
        size = self.size - offset if size < 0 else size
        padded = -(-size // 4) * 4
        self.ctx.flush()
        return bytes(self.ctx.device.queue.read_buffer(self.raw, offset, padded))[:size]

    def bind_to_storage_buffer(self, binding: int) -> None:
        self.ctx.storage_slots[binding] = self

    def bind_to_uniform_block(self, binding: int) -> None:
        self.ctx.uniform_slots[binding] = self

    def release(self) -> None:
        for slots in (self.ctx.storage_slots, self.ctx.uniform_slots):
            for b in [b for b, buf in slots.items() if buf is self]:
                del slots[b]
        self.ctx._bind_groups = {k: v for k, v in self.ctx._bind_groups.items()
                                 if all(buf is not self for _, buf in k[2])}
        if self.ctx._encoder is not None:
            self.ctx._doomed.append(self.raw)  # recorded commands still use it
        else:
            self.raw.destroy()


class _Uniform:
    def __init__(self, program: WgpuProgram, name: str):
        self._program, self._name = program, name

    @property
    def value(self) -> int:
        return self._program.values.get(self._name, 0)

    @value.setter
    def value(self, value: int) -> None:
        self._program.values[self._name] = int(value)


class WgpuProgram:
    def __init__(self, ctx: WgpuContext, shader: NagaShader):
        wgpu = ctx._wgpu
        self.ctx, self.shader = ctx, shader
        self.values: dict[str, int] = {}
        device = ctx.device
        module = device.create_shader_module(label="compute", code=shader.text)
        self.slots: list[list[int]] = [[], [], []]
        entries: list[list[dict]] = [[], [], []]
        for b in sorted(shader.bindings, key=lambda b: (b.group, b.binding)):
            self.slots[b.group].append(b.binding)
            layout = {"type": b.kind}
            if b.group == PASS_GROUP:
                layout.update(has_dynamic_offset=True, min_binding_size=UNIFORM_SLOT)
            entries[b.group].append({"binding": b.binding, "visibility": wgpu.ShaderStage.COMPUTE, "buffer": layout})
        self.layouts = [device.create_bind_group_layout(entries=e) for e in entries]
        self.pipeline = device.create_compute_pipeline(
            layout=device.create_pipeline_layout(bind_group_layouts=self.layouts),
            compute={"module": module, "entry_point": "main"})
        self.pass_bind_group = None
        if shader.uniforms:
            self.pass_bind_group = device.create_bind_group(layout=self.layouts[PASS_GROUP], entries=[
                {"binding": 0, "resource": {"buffer": ctx._ring, "offset": 0, "size": UNIFORM_SLOT}}])
        assert UNIFORM_GROUP == 1 and STORAGE_GROUP == 0  # the order of self.layouts

    def __contains__(self, name: str) -> bool:
        return name in self.shader.uniforms

    def __getitem__(self, name: str) -> _Uniform:
        if name not in self.shader.uniforms:
            raise KeyError(name)
        return _Uniform(self, name)

    def run(self, x: int = 1, y: int = 1, z: int = 1) -> None:
        self.ctx.dispatch(self, (x, y, z))

    def run_indirect(self, buffer: WgpuBuffer, offset: int = 0) -> None:
        self.ctx.dispatch(self, None, (buffer, offset))

    def release(self) -> None:
        self.pipeline = self.pass_bind_group = None
