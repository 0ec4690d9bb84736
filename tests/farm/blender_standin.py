"""A `blender` command line over the bpy module, for the farm tests only (a real farm runs real
Blender): the arguments a Flamenco Worker passes, taken in order as Blender takes them, with the
extension installed from its zip into this worker's own user directory.

Arguments: --version, -b/--background, -y/--enable-autoexec, --factory-startup, FILE.blend,
--scene NAME, --python-expr EXPR, -P/--python FILE, --python-exit-code N, -o/--render-output PATH,
-F/--render-format FORMAT, -s/--frame-start N, -e/--frame-end N, -f/--render-frame LIST (1,3,5..8)
and -a/--render-anim. Frames render as Blender renders them from its command line (the render
pipeline's animation path, which prints "Saved: '…'" and " Time: …" itself, and skips frames that
exist where the scene says not to overwrite).

Environment: VOXEL_PLANETS_STANDIN_ZIP, the extension's zip; BLENDER_USER_RESOURCES, the worker's
own user directory (the zip is installed there once)."""

from __future__ import annotations

import os
import sys
import traceback
from pathlib import Path

MODULE = "bl_ext.user_default.voxel_planets"


class Stop(Exception):
    def __init__(self, status: int) -> None:
        self.status = status


def frames_of(text: str) -> list[int]:
    """Blender's -f list: "1", "1,2", "3..6", mixed."""
    out = []
    for part in text.split(","):
        first, sep, last = part.partition("..")
        out.extend(range(int(first), int(last) + 1) if sep else [int(first)])
    return out


def start_blender():
    import bpy  # noqa: I001 - bpy first: it puts addon_utils on sys.path
    import addon_utils

    bpy.context.preferences.system.use_online_access = False
    bpy.context.preferences.use_preferences_save = False
    installed = Path(os.environ["BLENDER_USER_RESOURCES"]) / "extensions" / "user_default" / "voxel_planets"
    if not installed.exists():
        zip_path = os.environ["VOXEL_PLANETS_STANDIN_ZIP"]
        result = bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default",
                                                          enable_on_install=True)
        if result != {"FINISHED"}:
            raise Stop(1)
    if not all(addon_utils.check(MODULE)):
        addon_utils.enable(MODULE, default_set=True)
    return bpy


def run_python(bpy, source: str, name: str, scene_name: str | None, exit_code: int) -> None:
    scene = bpy.data.scenes.get(scene_name) if scene_name else None
    try:
        code = compile(source, name, "exec")
        if scene is not None:
            with bpy.context.temp_override(scene=scene):
                exec(code, {"__name__": "__main__"})
        else:
            exec(code, {"__name__": "__main__"})
    except SystemExit as exc:
        raise Stop(exc.code if isinstance(exc.code, int) else 1) from None
    except Exception:
        traceback.print_exc()
        if exit_code:
            raise Stop(exit_code) from None


def render(bpy, scene, frames: list[int]) -> None:
    """Each frame through the render pipeline's animation path, as Blender's -f does."""
    start, end = scene.frame_start, scene.frame_end
    try:
        for frame in frames:
            scene.frame_start = scene.frame_end = frame
            bpy.ops.render.render(animation=True, scene=scene.name)
    finally:
        scene.frame_start, scene.frame_end = start, end
    sys.stdout.flush()


def main(argv: list[str]) -> int:
    if "--version" in argv or "-v" in argv:
        import bpy

        print(f"Blender {bpy.app.version_string}")
        return 0
    bpy = start_blender()
    scene_name, exit_code = None, 0
    args = iter(argv)

    def scene():
        return bpy.data.scenes.get(scene_name) if scene_name else bpy.context.scene

    for arg in args:
        if arg in ("-b", "--background", "-y", "--enable-autoexec", "--factory-startup", "-noaudio"):
            continue
        if arg == "--python-exit-code":
            exit_code = int(next(args))
        elif arg == "--scene":
            scene_name = next(args)
            if scene_name not in bpy.data.scenes:
                print(f"Error: Scene \"{scene_name}\" not found", file=sys.stderr)
                return 1
        elif arg == "--python-expr":
            run_python(bpy, next(args), "<string>", scene_name, exit_code)
        elif arg in ("-P", "--python"):
            path = next(args)
            run_python(bpy, Path(path).read_text(), path, scene_name, exit_code)
        elif arg in ("-o", "--render-output"):
            scene().render.filepath = next(args)
        elif arg in ("-F", "--render-format"):
            scene().render.image_settings.file_format = next(args)
        elif arg in ("-s", "--frame-start"):
            scene().frame_start = int(next(args))
        elif arg in ("-e", "--frame-end"):
            scene().frame_end = int(next(args))
        elif arg in ("-f", "--render-frame"):
            render(bpy, scene(), frames_of(next(args)))
        elif arg in ("-a", "--render-anim"):
            bpy.ops.render.render(animation=True, scene=scene().name)
        elif arg.endswith(".blend"):
            if not Path(arg).is_file():
                print(f"Error: Cannot read file \"{arg}\": No such file or directory", file=sys.stderr)
                return 1
            bpy.ops.wm.open_mainfile(filepath=arg, load_ui=False)
        else:
            print(f"Error: unknown argument {arg!r} (this stand-in takes what a Flamenco Worker passes)",
                  file=sys.stderr)
            return 1
    return 0


if __name__ == "__main__":
    try:
        status = main(sys.argv[1:])
    except Stop as stop:
        status = stop.status
    sys.stdout.flush()
    sys.exit(status)
