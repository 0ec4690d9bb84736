"""Which planet an object belongs to: the planet Empty itself, or anything the planet made (region
objects, its ocean, atmosphere and clouds, baked meshes), which panels and operators resolve to their planet."""

from __future__ import annotations


def is_planet(obj) -> bool:
    return obj is not None and obj.type == "EMPTY" and obj.planet.is_planet


def planet_of(obj):
    """The planet `obj` is or belongs to, or None. A chunk, the ocean or a baked mesh is parented to
    its planet, so clicking any of them in the viewport shows the planet's panels."""
    if obj is None:
        return None
    if is_planet(obj):
        return obj
    parent = obj.parent
    if is_planet(parent) and _made_by(obj, parent):
        return parent
    return None


def _made_by(obj, planet) -> bool:
    from ..core.ownership import BAKED_PROP, REGION_PROP, SHELL_PROP
    from ..material.shells import shell_objects

    props = planet.planet
    return (REGION_PROP in obj or obj in shell_objects(props) or obj.get(SHELL_PROP) == props.uid
            or obj.get(BAKED_PROP) == props.uid)


def active_planet(context):
    """The planet of the active object, or None."""
    return planet_of(getattr(context, "active_object", None))


def has_planet(operator_cls, context) -> bool:
    """An operator's poll: whether a planet is active, telling the artist what to do when not."""
    if active_planet(context) is None:
        operator_cls.poll_message_set("Select a voxel planet, or one of its chunks")
        return False
    return True


def has_live_planet(operator_cls, context) -> bool:
    """An operator's poll for work that regenerates: a planet is active and not converted to mesh."""
    if not has_planet(operator_cls, context):
        return False
    if active_planet(context).planet.converted:
        operator_cls.poll_message_set("The planet is converted to mesh: Restore Live Planet first")
        return False
    return True
