import bpy
import numpy as np
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty
from mathutils import Matrix, Vector

from ..core.chunks import CHUNK_CELLS, chunk_origin_array
from ..core.fly_in import column_keys, fly_in_path, highest_hit, horizon_distance, relief_points, relief_view
from ..gpu.api import generate_chunks
from ..scene.planets import active_planet, has_planet


class PLANET_OT_fly_in_camera(bpy.types.Operator):
    """Key the scene camera falling from orbit to a few metres above the ground at the 3D cursor over
    the frame range, its height falling geometrically, ending with a view toward the horizon"""

    bl_idname = "planet.fly_in_camera"
    bl_label = "Add Fly-in Camera"
    bl_options = {"REGISTER", "UNDO"}

    frame_start: IntProperty(name="Start", description="First frame of the fall (the scene's start unless set)",
                             default=1, min=0)
    frame_end: IntProperty(name="End", description="Frame at which the camera reaches its end height (the "
                           "scene's end unless set)", default=250, min=1)
    start_altitude: FloatProperty(name="Start Altitude", description="Height above the ground at the first "
                                  "frame, in planet radii", default=2.0, min=1e-3, soft_max=10.0)
    end_height: FloatProperty(name="End Height", description="Height above the ground at the last frame",
                              default=2.0, min=1e-3, soft_max=1000.0, unit="LENGTH")
    end_pitch: FloatProperty(name="Final Pitch", description="The view at the last frame, above the horizontal "
                             "(negative: below it)", default=-0.0873, min=-1.5, max=1.0, subtype="ANGLE")
    facing: EnumProperty(name="Facing", description="Where the camera looks at the end of the fall", items=(
        ("RELIEF", "Toward Relief", "The heading in which the farthest hills or mountains rise over the horizon"),
        ("CAMERA", "Camera's Heading", "Where the scene camera faces now, across the fall"),
    ), default="RELIEF")
    new_camera: BoolProperty(name="New Camera", description="Key a new camera (made the scene's) instead of the "
                             "scene camera", default=False)

    @classmethod
    def poll(cls, context):
        return has_planet(cls, context)

    def execute(self, context):
        obj = active_planet(context)
        # The scene's frame range unless the caller (or the redo panel) set one.
        if not self.properties.is_property_set("frame_start"):
            self.frame_start = context.scene.frame_start
        if not self.properties.is_property_set("frame_end"):
            self.frame_end = context.scene.frame_end
        if self.frame_end <= self.frame_start:
            self.report({"ERROR"}, "'End' must come after 'Start'")
            return {"CANCELLED"}
        try:
            planet, _ = obj.planet.to_settings(render=True)  # the frames render at the render detail
        except ValueError as exc:
            self.report({"ERROR"}, f"Invalid planet settings: {exc}")
            return {"CANCELLED"}
        to_planet = obj.matrix_world.inverted()
        scale = max(obj.matrix_world.to_scale())
        scene = context.scene
        up = self._target(to_planet, scene, planet.radius)
        ground = self._ground(up, planet)
        if ground is None:
            self.report({"ERROR"}, "No ground under the 3D cursor: place it on the planet's surface")
            return {"CANCELLED"}
        at_sea = obj.planet.ocean and ground < planet.radius + obj.planet.ocean_level
        if at_sea:  # the camera ends above the water, not above the sea floor under it
            ground = planet.radius + obj.planet.ocean_level
        start, end = self.start_altitude * planet.radius, self.end_height / scale
        if start <= end:
            self.report({"ERROR"}, "'Start Altitude' must be above 'End Height'")
            return {"CANCELLED"}
        camera = scene.camera
        ahead = None
        if self.facing == "RELIEF":
            sea = planet.radius + obj.planet.ocean_level if obj.planet.ocean else None
            ahead = self.relief(up, ground, end, planet, sea)[0]
        elif camera is not None:  # face where the camera faced, across the fall
            ahead = to_planet.to_3x3() @ (camera.matrix_world.to_quaternion() @ Vector((0.0, 0.0, -1.0)))
        if self.new_camera or camera is None or camera.type != "CAMERA":
            camera = bpy.data.objects.new("Fly-in Camera", bpy.data.cameras.new("Fly-in Camera"))
            context.collection.objects.link(camera)
            scene.camera = camera
        path = fly_in_path(up, ground, start, end, self.end_pitch, self.frame_end - self.frame_start + 1, ahead)
        self._key(camera, obj, path, up)
        camera.data.clip_start = min(camera.data.clip_start, 0.25 * self.end_height)
        camera.data.clip_end = max(camera.data.clip_end, 4.0 * (start + planet.outer_radius) * scale)
        self.report({"INFO"}, f"Keyed {camera.name} over frames {self.frame_start}-{self.frame_end}: "
                              f"{start * scale:,.0f} m down to {self.end_height:g} m above the "
                              + ("sea" if at_sea else "ground"))
        return {"FINISHED"}

    @staticmethod
    def _target(to_planet, scene, radius: float) -> np.ndarray:
        """The direction from the planet's centre to the 3D cursor (or, with the cursor at the centre,
        to the scene camera; else up)."""
        for point in (scene.cursor.location, scene.camera.matrix_world.translation if scene.camera else None):
            if point is not None:
                local = np.array(to_planet @ point, np.float64)
                if np.linalg.norm(local) > 1e-3 * radius:
                    return local / np.linalg.norm(local)
        return np.array((0.0, 0.0, 1.0))

    @staticmethod
    def _ground(up: np.ndarray, planet) -> float | None:
        """The ground's distance from the centre along `up`, on the finest chunks' meshes there."""
        return PLANET_OT_fly_in_camera._grounds([up], planet, 0)[0]

    @staticmethod
    def _grounds(ups, planet, level: int) -> list[float | None]:
        """The ground's distance from the centre along each of `ups`, on the meshes of `level`'s chunks
        there (generated together: neighbouring columns share chunks)."""
        columns = [column_keys(up, planet.inner_radius, planet.outer_radius, planet.voxel_size, level) for up in ups]
        keys = sorted({key for column in columns for key in column})
        meshes = dict(zip(keys, generate_chunks(keys, planet)))
        out = []
        for up, column in zip(ups, columns):
            found = [meshes[key] for key in column if meshes[key].triangle_count]
            if not found:
                out.append(None)
                continue
            positions = np.concatenate([m.positions.astype(np.float64) + chunk_origin_array(m.key) * planet.voxel_size
                                        for m in found])
            counts = np.cumsum([0] + [m.vertex_count for m in found[:-1]])
            triangles = np.concatenate([m.triangles.astype(np.int64) + c for m, c in zip(found, counts)])
            out.append(highest_hit(up, positions, triangles))
        return out

    @staticmethod
    def relief(up: np.ndarray, ground: float, eye_height: float, planet,
               sea: float | None) -> tuple[np.ndarray, float, float]:
        """(heading, distance, angle): the heading in which the farthest relief shows over the horizon
        from the end of the fall (core.fly_in.relief_view), found on coarse chunks whose edge is about
        the eye's horizon (hills, not pebbles, matter); the sea (its radius, or None) hides the ground
        under it."""
        horizon = horizon_distance(ground, eye_height)
        level = max(0, min(20, int(round(np.log2(max(horizon / (CHUNK_CELLS * planet.voxel_size), 1.0))))))
        headings, directions = relief_points(up, ground, eye_height)
        found = PLANET_OT_fly_in_camera._grounds(list(directions.reshape(-1, 3)), planet, level)
        radii = np.array([np.nan if r is None else r for r in found]).reshape(directions.shape[:2])
        if sea is not None:
            radii = np.fmax(radii, sea)
        heading, distance, angle = relief_view(up, directions, radii, ground + eye_height)
        return headings[heading], distance, angle

    def _key(self, camera, planet_obj, path, up: np.ndarray) -> None:
        """Key the camera's place and rotation at every frame of the path (planet space to world). The
        camera's right stays across the fall's heading, so the view tilts without rolling."""
        world = planet_obj.matrix_world
        turn = world.to_3x3()
        world_up = (turn @ Vector(up)).normalized()
        last = (turn @ Vector(path[-1][1])).normalized()
        right = last.cross(world_up).normalized()  # every frame's forward lies in one plane with `up`
        camera.rotation_mode = "QUATERNION"  # no Euler flips where the view turns past straight down
        previous = None
        for frame, (location, forward) in enumerate(path, start=self.frame_start):
            f = (turn @ Vector(forward)).normalized()
            rotation = Matrix((right, right.cross(f), -f)).transposed().to_quaternion()
            if previous is not None:
                rotation.make_compatible(previous)
            previous = rotation
            camera.matrix_world = Matrix.LocRotScale(world @ Vector(location), rotation, camera.matrix_world.to_scale())
            camera.keyframe_insert("location", frame=frame)
            camera.keyframe_insert("rotation_quaternion", frame=frame)
