"""The custom-property tags that mark what a planet owns in a .blend, and the planet pointers they
pair with: plain strings, shared by every part that makes, finds or removes a planet's data. The
names are saved in files: they never change."""

UID_PROP = "voxel_planet_uid"  # on region objects, their meshes, the chunk collection and the materials
REGION_PROP = "voxel_planet_region"  # a region object's region label
STAGED_PROP = "voxel_planet_staged"  # a mesh filled ahead for a region, not shown yet (scene_writer.py)
BAKED_PROP = "voxel_planet_baked"  # a conversion's collection and meshes: which planet they came from
# The tag on every shell (ocean, atmosphere, clouds). Its name is older than the atmosphere and clouds.
SHELL_PROP = "voxel_planet_ocean"
SHELL_ROLE_PROP = "voxel_planet_shell"  # which pointer a shell belongs to (files from before it hold only oceans)
SHELL_POINTERS = ("ocean_object", "atmosphere_object", "clouds_object")  # PlanetProperties pointers
MATERIAL_ROLE_PROP = "voxel_planet_material"  # which role a planet's material plays
# The planet property that points at each material role.
MATERIAL_POINTERS = {"surface": "surface_material", "ocean": "ocean_material", "atmosphere": "atmosphere_material",
                     "clouds": "clouds_material"}
