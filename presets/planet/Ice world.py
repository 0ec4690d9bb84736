import bpy

obj = bpy.context.active_object
planet = (obj if obj.planet.is_planet else obj.parent).planet

planet.radius = 2200.0
planet.voxel_size = 8.0
planet.seed = 41
planet.frequency = 1 / 500
planet.amplitude = 36.0
planet.octaves = 6
planet.lacunarity = 2.0
planet.persistence = 0.45
planet.min_height = 0.15
planet.continents = True
planet.continent_frequency = 1 / 2200
planet.continent_threshold = 0.1
planet.ocean_depth = 18.0
planet.ridges = True
planet.ridge_height = 22.0
planet.warp = False
planet.terraces = False
planet.caves = False
planet.ocean = True
planet.ocean_level = 2.0
planet.ocean_color = (0.2, 0.5, 0.75, 1.0)
planet.ocean_emission = 0.0
planet.gradient = 'ICE'
planet.surface_style = 'BIOMES'
planet.polar_caps = 0.3
planet.snow_line = 0.25
planet.atmosphere = True
planet.atmosphere_style = 'AUTO'
planet.atmosphere_thickness = 0.03
planet.atmosphere_density = 1.2
planet.atmosphere_falloff = 0.3
planet.atmosphere_color = (0.3, 0.55, 1.0, 1.0)
planet.clouds = False
