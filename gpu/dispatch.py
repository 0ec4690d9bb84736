"""How the pass pipeline calls its context: dispatches, barriers and the final sync through native_gl
where it is loaded (its ctypes calls release the GIL while llvmpipe computes inside them), else
through the context's own calls (moderngl's, or the WebGPU context's). A mixin of compute_passes.ComputePasses,
which sets `ctx` and `native`."""

from __future__ import annotations


class Dispatch:
    def _run(self, program, x: int, y: int = 1, z: int = 1) -> None:
        if self.native is not None:
            self.native.run(program, x, y, z)
        else:
            program.run(x, y, z)

    def _run_indirect(self, program, buffer, offset: int) -> None:
        if self.native is not None:
            self.native.run_indirect(program, buffer, offset)
        else:
            program.run_indirect(buffer, offset=offset)

    def _barrier(self) -> None:
        if self.native is not None:
            self.native.barrier()
        else:
            self.ctx.memory_barrier()

    def _finish(self) -> None:
        if self.native is not None:
            self.native.finish()

    @staticmethod
    def _set(program, **uniforms) -> None:
        for name, value in uniforms.items():
            if name in program:
                program[name].value = value
