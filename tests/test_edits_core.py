"""Sculpt edits as data (core/edits.py), pure: validation, hashing, which chunks a change reaches, the
chunks the planner adds outside the band, and the stroke logic that turns a mouse path into stamps."""

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from voxel_planets.core.edits import (
    COLUMN,
    NO_EDITS,
    Edits,
    chunk_boxes,
    make_edit,
    stale_keys,
    stroke_stamps,
    touching,
)
from voxel_planets.core.settings import LodSettings, PlanetSettings, TerrainLayers
from voxel_planets.lod import plan

PLANET = PlanetSettings(radius=300.0, voxel_size=4.0,
                        layers=TerrainLayers(continents=False, ridges=False, erosion=False))


def test_edits_hash_by_content_and_are_part_of_the_settings():
    a = Edits([make_edit("ADD", (0, 0, 300), 10.0)])
    b = Edits([make_edit("ADD", (0, 0, 300), 10.0)])
    assert a == b and hash(a) == hash(b) and a != NO_EDITS
    with_a = PlanetSettings(radius=300.0, edits=a)
    assert with_a == PlanetSettings(radius=300.0, edits=b) and with_a != PlanetSettings(radius=300.0)
    assert with_a.base == PlanetSettings(radius=300.0) and with_a.base.edits is NO_EDITS
    assert not a.array.flags.writeable  # immutable, like the settings holding it
    assert a.appended(make_edit("SUBTRACT", (1, 2, 3), 5.0)).head(1) == a


@pytest.mark.parametrize("args, message", [
    (dict(op="ADD", centre=(math.nan, 0, 0), radius=5.0), "Stamp location"),
    (dict(op="ADD", centre=(0, math.inf, 0), radius=5.0), "Stamp location"),
    (dict(op="ADD", centre=(0, 0, 0), radius=0.0), "Stamp radius must be > 0"),
    (dict(op="ADD", centre=(0, 0, 0), radius=-3.0), "Stamp radius must be > 0"),
    (dict(op="ADD", centre=(0, 0, 0), radius=500.0, planet_radius=300.0), "beyond the planet"),
    (dict(op="ADD", centre=(0, 0, 0), radius=5.0, strength=1.5), "Stamp strength"),
    (dict(op="ADD", centre=(0, 0, 0), radius=5.0, blend=-1.0), "Stamp blend"),
    (dict(op="SMUDGE", centre=(0, 0, 0), radius=5.0), "Stamp mode"),
    (dict(op="FLATTEN", centre=(0, 0, 0), radius=5.0, shape="BOX"), "Flatten works on a sphere"),
])
def test_bad_stamps_raise_naming_the_field(args, message):
    with pytest.raises(ValueError, match=message):
        make_edit(**args)


def test_settings_refuse_an_edit_bigger_than_the_planet():
    edits = Edits([make_edit("SUBTRACT", (0, 0, 0), 400.0)])
    with pytest.raises(ValueError, match="beyond the planet"):
        PlanetSettings(radius=300.0, edits=edits)


def test_stale_keys_are_the_chunks_whose_sample_box_meets_a_changed_edit():
    keys = sorted(plan((0.0, 0.0, 340.0), PLANET, LodSettings(rings=2)))
    first = Edits([make_edit("SUBTRACT", (0, 0, 300), 30.0, blend=5.0)])
    second = first.appended(make_edit("ADD", (40, -295, 30), 20.0))
    lo, hi = second.bounds_for(PLANET.voxel_size)
    klo, khi = chunk_boxes(keys, PLANET.voxel_size)
    centre, reach = np.array([40.0, -295.0, 30.0]), 20.0 + 2 * PLANET.voxel_size  # radius + the narrowest fade
    in_box = [bool(((klo[i] <= hi[1]) & (khi[i] >= lo[1])).all()) for i in range(len(keys))]
    near = [np.linalg.norm(np.clip(centre, klo[i], khi[i]) - centre) < reach for i in range(len(keys))]
    expected = {k for k, a, b in zip(keys, in_box, near) if a and b}
    assert {k for k, a, b in zip(keys, in_box, near) if a and not b}  # its box's corners are left out
    assert expected and stale_keys(keys, first, second, PLANET.voxel_size) == expected  # only the new edit
    assert stale_keys(keys, second, first, PLANET.voxel_size) == expected  # its undo, the same chunks
    assert not stale_keys(keys, second, Edits(np.array(second.array)), PLANET.voxel_size)
    per_chunk = touching(keys, second, PLANET.voxel_size)
    assert {k for k, t in zip(keys, per_chunk) if 1 in t} == expected
    assert all(list(t) == sorted(t) for t in per_chunk)  # in the order they apply


def test_the_planner_adds_the_chunks_a_raise_above_the_band_reaches():
    top = PLANET.outer_radius + 60.0
    edits = Edits([make_edit("ADD", (0, 0, top), 20.0)])
    lod = LodSettings(rings=2)
    plain = plan((0.0, 0.0, 420.0), PLANET, lod)
    edited = plan((0.0, 0.0, 420.0), PlanetSettings(**{**PLANET.__dict__, "edits": edits}), lod)
    added = edited - plain
    assert plain < edited and added
    lo, hi = edits.bounds_for(PLANET.voxel_size)
    klo, khi = chunk_boxes(sorted(added), PLANET.voxel_size)
    assert (((klo <= hi[0]) & (khi >= lo[0])).all(axis=1)).all()  # each added chunk meets the edit
    # A dig in the open air adds nothing: only a raise makes surface above the band.
    dug = Edits([make_edit("SUBTRACT", (0, 0, top), 20.0)])
    assert plan((0.0, 0.0, 420.0), PlanetSettings(**{**PLANET.__dict__, "edits": dug}), lod) == plain


def test_a_stroke_stamps_every_spacing_along_its_path():
    stamps, carried = stroke_stamps([(0, 0, 0), (10, 0, 0), (10, 5, 0)], 4.0)
    assert np.allclose(stamps, [(0, 0, 0), (4, 0, 0), (8, 0, 0), (10, 2, 0)])
    assert carried == pytest.approx(3.0)
    assert stroke_stamps([], 4.0) == ([], 0.0)
    with pytest.raises(ValueError, match="Brush spacing"):
        stroke_stamps([(0, 0, 0)], 0.0)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(*[st.floats(-50, 50)] * 3), min_size=1, max_size=12), st.floats(0.5, 20.0))
def test_a_stroke_fed_point_by_point_stamps_as_one_fed_at_once(points, spacing):
    whole, _ = stroke_stamps(points, spacing)
    fed, carried, last = [], None, None
    for p in points:
        out, carried = stroke_stamps([p] if last is None else [last, p], spacing, carried)
        fed += out
        last = p
    assert np.allclose(np.array(fed).reshape(-1, 3), np.array(whole).reshape(-1, 3))
    path = sum(math.dist(a, b) for a, b in zip(points, points[1:]))
    assert len(whole) - 1 in {math.floor(path / spacing - 1e-9), math.floor(path / spacing + 1e-9)}
    gaps = [math.dist(a, b) for a, b in zip(whole, whole[1:])]
    assert all(g <= spacing + 1e-6 for g in gaps)  # never farther apart than the spacing


def test_edit_rows_keep_their_columns():
    row = make_edit("SUBTRACT", (1, 2, 3), 7.0, 0.5, 2.0, "CAPSULE", (4, 5, 6))
    assert row[COLUMN["op"]] == 1 and row[COLUMN["shape"]] == 2
    assert tuple(row[2:5]) == (1, 2, 3) and tuple(row[5:8]) == (4, 5, 6)
    assert (row[COLUMN["radius"]], row[COLUMN["strength"]], row[COLUMN["blend"]]) == (7.0, 0.5, 2.0)
