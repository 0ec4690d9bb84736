"""The standalone OpenGL context the generator thread owns: EGL first, the platform's own elsewhere,
and whether its device is a CPU driver (Mesa's llvmpipe and the like)."""

from __future__ import annotations

import os

CPU_DEVICE_NAMES = ("llvmpipe", "softpipe", "lavapipe", "swiftshader", "microsoft basic render")


class GlUnavailable(RuntimeError):
    """EGL or GL 4.3 compute is missing; the message is the one-line reason for the panel."""


def create_context():
    """A standalone headless context with compute shaders, or GlUnavailable saying why not.

    EGL first (Linux, including NVIDIA's headless drivers); elsewhere the platform's own standalone
    context (WGL on Windows; macOS stops at OpenGL 4.1 and so ends in the CPU fallback).
    """
    import sys

    try:
        import moderngl
    except ImportError as exc:  # the wheel for this platform is missing
        raise GlUnavailable(f"moderngl not available ({exc})") from exc
    attempts = [{"backend": "egl"}] + ([] if sys.platform.startswith("linux") else [{}])
    llvmpipe_threads()
    reason = ""
    for options in attempts:
        try:
            return moderngl.create_context(standalone=True, require=430, **options)
        except Exception as exc:  # noqa: BLE001 - any driver failure means "try the next, then the CPU"
            text = str(exc).strip()
            reason = reason or (text.splitlines()[0] if text else type(exc).__name__)
    raise GlUnavailable(f"no OpenGL 4.3 compute ({reason})")


def llvmpipe_threads() -> None:
    """Give Mesa's llvmpipe (the CPU driver, where no GPU is) twice as many threads as cores, unless
    the user chose (LP_NUM_THREADS, read when the first context is made; other drivers ignore it). Its
    threads share the cores with Blender's main thread, which fills meshes meanwhile: with one thread a
    core they lose that race, and a dispatch waits for its slowest thread (docs/performance.md)."""
    os.environ.setdefault("LP_NUM_THREADS", str(min(32, 2 * (os.cpu_count() or 1))))


def runs_on_cpu(info: dict) -> bool:
    """Whether a context's device is a CPU driver (Mesa's llvmpipe and the like), from its info."""
    return bool(info.get("CPU_DEVICE")) or any(n in str(info.get("GL_RENDERER", "")).lower() for n in CPU_DEVICE_NAMES)
