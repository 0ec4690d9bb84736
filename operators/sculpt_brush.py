"""The sculpt brush: a modal operator that only feeds scene.sculpt.Stroke with the surface under the mouse.

LMB drags a stroke (Ctrl digs instead of raising), F and Shift+F size the radius and the strength with
the mouse (click to keep, Esc or right-click to go back), Esc or right-click during a stroke takes the
stroke back, and Esc, right-click or Enter otherwise ends the brush. Each finished stroke is one undo step.
"""

import math

import bpy

from ..core.ownership import REGION_PROP
from ..scene.planets import active_planet, has_live_planet, planet_of
from ..scene.sculpt import Stroke, planet_length, planet_point

CIRCLE_SEGMENTS = 48


def view_region(area):
    """The 3D view's main region and its view: the operator may run from the sidebar's button, whose
    own region is the panel's."""
    region = next((r for r in area.regions if r.type == "WINDOW"), None)
    return region, area.spaces.active.region_3d


def surface_hit(context, event, planet_obj, region, rv3d):
    """(world location, world normal) of the planet's surface under the mouse, or None."""
    from bpy_extras import view3d_utils

    mouse = (event.mouse_x - region.x, event.mouse_y - region.y)
    if not (0 <= mouse[0] < region.width and 0 <= mouse[1] < region.height):
        return None  # over the sidebar, the header or another area
    origin = view3d_utils.region_2d_to_origin_3d(region, rv3d, mouse)
    direction = view3d_utils.region_2d_to_vector_3d(region, rv3d, mouse)
    depsgraph = context.evaluated_depsgraph_get()
    for _ in range(8):  # step through other objects (the ocean, the air) to the ground
        hit, location, normal, _, obj, _ = context.scene.ray_cast(depsgraph, origin, direction)
        if not hit:
            return None
        if obj is not None and planet_of(obj) == planet_obj and REGION_PROP in obj:
            return location, normal
        origin = location + direction * 1e-3 * max(1.0, planet_obj.planet.radius * 1e-3)
    return None


class PLANET_OT_sculpt(bpy.types.Operator):
    """Sculpt the planet in the viewport: drag to raise (Ctrl: dig), F radius, Shift+F strength,
    Esc or right-click ends"""

    bl_idname = "planet.sculpt"
    bl_label = "Sculpt Planet"
    bl_options = {"REGISTER"}

    @classmethod
    def poll(cls, context):
        if not has_live_planet(cls, context):
            return False
        if context.area is None or context.area.type != "VIEW_3D":
            cls.poll_message_set("Run the brush from a 3D viewport")
            return False
        return True

    def invoke(self, context, event):
        self.region, self.rv3d = view_region(context.area)
        if self.region is None:
            self.report({"ERROR"}, "The 3D viewport has no main region to sculpt in")
            return {"CANCELLED"}
        self.planet_obj = active_planet(context)
        self.stroke = None
        self.adjust = None  # ("radius" | "strength", value before, mouse x at start)
        self.hit = None
        self._handle = bpy.types.SpaceView3D.draw_handler_add(self._draw, (), "WINDOW", "POST_VIEW")
        context.window_manager.modal_handler_add(self)
        context.workspace.status_text_set("Sculpt: drag to raise, Ctrl+drag to dig · F radius · "
                                          "Shift+F strength · Esc/right-click ends")
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        brush = context.scene.planet_brush
        self.region.tag_redraw()
        if self.adjust is not None:
            return self._adjusting(context, event, brush)
        if event.type == "MOUSEMOVE":
            self.hit = surface_hit(context, event, self.planet_obj, self.region, self.rv3d)
            if self.stroke is None:
                return {"PASS_THROUGH"}  # hovering: the interface under the mouse keeps working
            if self.hit is not None:
                self._extend(context)
            return {"RUNNING_MODAL"}
        if event.type == "LEFTMOUSE" and event.value == "PRESS":
            self.hit = surface_hit(context, event, self.planet_obj, self.region, self.rv3d)
            if self.hit is None:
                return {"PASS_THROUGH"}  # a click beside the planet, or in the sidebar's brush settings
            return self._begin_stroke(context, event, brush)
        if event.type == "LEFTMOUSE" and event.value == "RELEASE" and self.stroke is not None:
            if self.stroke.stamps:
                bpy.ops.ed.undo_push(message="Planet Stroke")
            self.stroke = None
            return {"RUNNING_MODAL"}
        if event.type in {"ESC", "RIGHTMOUSE"} and event.value == "PRESS":
            if self.stroke is not None:
                self.stroke.cancel()
                self.stroke = None
                return {"RUNNING_MODAL"}
            return self._finish(context)
        if event.type in {"RET", "NUMPAD_ENTER"} and event.value == "PRESS" and self.stroke is None:
            return self._finish(context)
        if event.type == "F" and event.value == "PRESS" and self.stroke is None:
            name = "strength" if event.shift else "radius"
            self.adjust = (name, getattr(brush, name), event.mouse_x)
            return {"RUNNING_MODAL"}
        return {"PASS_THROUGH"}  # navigation and everything else keep working

    def _begin_stroke(self, context, event, brush):
        mode = brush.mode
        if event.ctrl and mode == "ADD":
            mode = "SUBTRACT"
        elif event.ctrl and mode == "SUBTRACT":
            mode = "ADD"
        obj = self.planet_obj
        try:
            self.stroke = Stroke(obj, mode, planet_length(obj, brush.radius), brush.strength,
                                 planet_length(obj, brush.blend), brush.spacing, roughness=brush.roughness)
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            return {"RUNNING_MODAL"}
        self._extend(context)
        return {"RUNNING_MODAL"}

    def _extend(self, context) -> None:
        try:
            self.stroke.add_point(planet_point(self.planet_obj, self.hit[0]))
        except ValueError as exc:
            self.report({"ERROR"}, str(exc))
            self.stroke.cancel()
            self.stroke = None

    def _adjusting(self, context, event, brush):
        name, before, x0 = self.adjust
        if event.type == "MOUSEMOVE":
            delta = (event.mouse_x - x0) / 200.0
            value = before * math.exp(delta) if name == "radius" else min(1.0, max(0.01, before + delta / 2.0))
            setattr(brush, name, value)
        elif event.type in {"LEFTMOUSE", "RET", "NUMPAD_ENTER"} and event.value == "PRESS":
            self.adjust = None
        elif event.type in {"ESC", "RIGHTMOUSE"} and event.value == "PRESS":
            setattr(brush, name, before)
            self.adjust = None
        return {"RUNNING_MODAL"}

    def _finish(self, context):
        bpy.types.SpaceView3D.draw_handler_remove(self._handle, "WINDOW")
        context.workspace.status_text_set(None)
        self.region.tag_redraw()
        return {"FINISHED"}

    def cancel(self, context):
        """Blender ends the operator (a file load, quitting): the stroke in progress is taken back."""
        if self.stroke is not None:
            try:
                self.stroke.cancel()
            except ReferenceError:  # the planet went with the file: nothing left to take back
                pass
        bpy.types.SpaceView3D.draw_handler_remove(self._handle, "WINDOW")
        if context.workspace is not None:
            context.workspace.status_text_set(None)

    def _draw(self):
        """The brush circle on the surface under the mouse, in the planet's tangent plane there."""
        if self.hit is None:
            return
        from gpu_extras.batch import batch_for_shader
        from mathutils import Vector

        import gpu

        location, normal = self.hit
        brush = bpy.context.scene.planet_brush
        up = Vector(normal).normalized()
        side = up.orthogonal().normalized()
        other = up.cross(side)
        points = [location + (side * math.cos(a) + other * math.sin(a)) * brush.radius
                  for a in (2 * math.pi * i / CIRCLE_SEGMENTS for i in range(CIRCLE_SEGMENTS + 1))]
        dig = brush.mode == "SUBTRACT"
        colour = (1.0, 0.45, 0.3, 0.9) if dig else (0.4, 0.8, 1.0, 0.9)
        shader = gpu.shader.from_builtin("UNIFORM_COLOR")
        batch = batch_for_shader(shader, "LINE_STRIP", {"pos": [tuple(p) for p in points]})
        gpu.state.line_width_set(2.0)
        gpu.state.blend_set("ALPHA")
        shader.uniform_float("color", (colour[0], colour[1], colour[2], colour[3] * (0.4 + 0.6 * brush.strength)))
        batch.draw(shader)
        gpu.state.blend_set("NONE")
        gpu.state.line_width_set(1.0)
