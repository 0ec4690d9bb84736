"""The few GL entry points the generator calls on its hot path, called through ctypes so that the
Python GIL is released while they run.

moderngl holds the GIL inside every call. llvmpipe runs compute work inside glDispatchCompute, and a
GPU driver blocks in the first read after a dispatch, so with moderngl alone Blender's main thread
would stall for the whole batch although generation runs on its own thread.
ctypes releases the GIL during foreign calls. Where the entry points cannot be found (no EGL library,
another platform), NativeGL is None and the backend falls back to moderngl's own calls.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os

GL_DISPATCH_INDIRECT_BUFFER = 0x90EE
GL_ALL_BARRIER_BITS = 0xFFFFFFFF


class NativeGL:
    def __init__(self) -> None:
        name = ctypes.util.find_library("EGL") or "libEGL.so.1"
        egl = ctypes.CDLL(name)
        get_proc = egl.eglGetProcAddress
        get_proc.restype = ctypes.c_void_p
        get_proc.argtypes = [ctypes.c_char_p]

        def entry(symbol: str, *argtypes):
            address = get_proc(symbol.encode())
            if not address:
                raise OSError(f"{symbol} not found")
            return ctypes.CFUNCTYPE(None, *argtypes)(address)

        self.use_program = entry("glUseProgram", ctypes.c_uint)
        self.dispatch_compute = entry("glDispatchCompute", ctypes.c_uint, ctypes.c_uint, ctypes.c_uint)
        self.dispatch_compute_indirect = entry("glDispatchComputeIndirect", ctypes.c_ssize_t)
        self.bind_buffer = entry("glBindBuffer", ctypes.c_uint, ctypes.c_uint)
        self.finish = entry("glFinish")
        self.memory_barrier = entry("glMemoryBarrier", ctypes.c_uint)

    def run(self, program, x: int, y: int = 1, z: int = 1) -> None:
        self.use_program(program.glo)
        self.dispatch_compute(x, y, z)

    def barrier(self) -> None:
        self.memory_barrier(GL_ALL_BARRIER_BITS)

    def run_indirect(self, program, buffer, offset: int) -> None:
        self.bind_buffer(GL_DISPATCH_INDIRECT_BUFFER, buffer.glo)
        self.use_program(program.glo)
        self.dispatch_compute_indirect(offset)


def load() -> NativeGL | None:
    if os.environ.get("VOXEL_PLANETS_NATIVE_GL", "1") == "0":  # diagnostics: moderngl's own calls only
        return None
    try:
        return NativeGL()
    except (OSError, AttributeError):
        return None
