"""What the streamer remembers per planet between refreshes (not saved: rebuilt after a file load)."""

from __future__ import annotations

from dataclasses import dataclass, field

from ..core.chunks import ChunkKey
from ..gpu.mesh import ChunkMesh
from ..lod import Planner


@dataclass
class PlanetState:
    uid: str
    planner: Planner = field(default_factory=Planner)
    settings: object = None  # PlanetSettings the built chunks were made with
    chunks: dict[ChunkKey, ChunkMesh] = field(default_factory=dict)  # shown now
    dirty: bool = True  # settings edited since the last refresh


_states: dict[str, PlanetState] = {}


def state_for(uid: str) -> PlanetState:
    state = _states.get(uid)
    if state is None:
        state = _states[uid] = PlanetState(uid)
    return state


def forget(uid: str) -> None:
    _states.pop(uid, None)


def forget_all() -> None:
    _states.clear()


def known_uids() -> list[str]:
    return list(_states)
