"""One operator per file; thin: each calls plain functions from scene/ and schedule/."""

from .add_planet import PLANET_OT_add
from .bake_planet import PLANET_OT_bake
from .clear_cache import PLANET_OT_clear_cache
from .clear_edits import PLANET_OT_clear_edits
from .clear_planet import PLANET_OT_clear
from .fill_cache import PLANET_OT_fill_cache
from .fly_in_camera import PLANET_OT_fly_in_camera
from .live_toggle import PLANET_OT_live_toggle
from .planet_presets import PLANET_MT_presets, PLANET_OT_preset_add
from .refresh_planet import PLANET_OT_refresh
from .restore_planet import PLANET_OT_restore
from .sculpt_brush import PLANET_OT_sculpt
from .stamp_edit import PLANET_OT_stamp

classes = (PLANET_OT_add, PLANET_OT_refresh, PLANET_OT_clear, PLANET_OT_live_toggle, PLANET_MT_presets,
           PLANET_OT_preset_add, PLANET_OT_bake, PLANET_OT_restore, PLANET_OT_stamp, PLANET_OT_sculpt,
           PLANET_OT_clear_edits, PLANET_OT_fly_in_camera, PLANET_OT_clear_cache,
           PLANET_OT_fill_cache)
