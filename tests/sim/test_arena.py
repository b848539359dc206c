"""The arena spec of a layout: walls on the boundary, tags where the map says, markings inert."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from pgswarm.errors import ConfigError
from pgswarm.scenario import TagSpec, load_scenario
from pgswarm.sim.arena import ARENA_XML, ArenaOptions, arena_spec, validate_layout
from pgswarm.sim.tags import tag_frame

LAYOUTS = [
    load_scenario(s).layout(name)
    for s in ("brick_layering", "two_walls")
    for name in ("physical", "large")
]


def _geom(model: mujoco.MjModel, name: str) -> int:
    return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)


@pytest.mark.parametrize("layout", LAYOUTS, ids=lambda lay: lay.name)
def test_arena_compiles_with_walls_tags_and_markings(layout) -> None:
    options = ArenaOptions()
    model = arena_spec(layout, options).compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert model.opt.timestep == pytest.approx(0.002)
    assert model.opt.integrator == mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    assert model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    ax, ay = layout.arena
    # Inner wall faces lie on the arena boundary; walls reach wall_height.
    faces = {
        "wall_north": (1, +1, ay / 2),
        "wall_south": (1, -1, -ay / 2),
        "wall_east": (0, +1, ax / 2),
        "wall_west": (0, -1, -ax / 2),
    }
    for name, (axis, sign, face) in faces.items():
        g = _geom(model, name)
        assert g >= 0 and model.geom_contype[g] and model.geom_conaffinity[g]
        inner = data.geom_xpos[g][axis] - sign * model.geom_size[g][axis]
        assert inner == pytest.approx(face)
        assert data.geom_xpos[g][2] + model.geom_size[g][2] == pytest.approx(layout.wall_height)
    for tag in layout.tags:
        g = _geom(model, f"tag_{tag.id}")
        assert g >= 0 and model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0
        rotation, origin = tag_frame(tag)
        assert np.allclose(data.geom_xmat[g].reshape(3, 3), rotation, atol=1e-9)
        assert np.allclose(data.geom_xpos[g], origin, atol=1e-3)
        # Printed square = black square + quiet border.
        printed = tag.size * (8 + 2 * options.tag_quiet_cells) / 8
        assert 2 * model.geom_size[g][0] == pytest.approx(printed)
        mat = model.geom_matid[g]
        tex = model.mat_texid[mat][mujoco.mjtTextureRole.mjTEXROLE_RGB]
        assert model.tex_width[tex] == model.tex_height[tex] == 10 * options.tag_cell_px
    markings = ["field", *(f"area_{n}" for n in layout.area_order)]
    for name in markings:
        g = _geom(model, name)
        assert g >= 0 and model.geom_contype[g] == 0 and model.geom_conaffinity[g] == 0
        assert data.geom_xpos[g][2] + model.geom_size[g][2] < 0.002
    assert np.allclose(data.geom_xpos[_geom(model, "field")][:2], layout.field.center)
    assert mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_CAMERA, "overview") >= 0


def _with_tag(layout, **changes):
    tag = dataclasses.replace(layout.tags[0], **changes)
    return dataclasses.replace(layout, tags=(tag, *layout.tags[1:]))


def test_bad_tags_are_clear_errors() -> None:
    layout = LAYOUTS[0]
    with pytest.raises(ConfigError, match=r"tags\[0\]\.facing.*choices"):
        validate_layout(_with_tag(layout, facing=(0.6, 0.8)))
    with pytest.raises(ConfigError, match=r"tags\[0\]\.position.*wall face is at 1\.0"):
        validate_layout(_with_tag(layout, position=(-0.7, 0.9, 0.15)))
    with pytest.raises(ConfigError, match=r"outside the wall \(0\.\.0\.3 m\)"):
        validate_layout(_with_tag(layout, position=(-0.7, 1.0, 0.28)))
    with pytest.raises(ConfigError, match="runs past the end of the north wall"):
        validate_layout(_with_tag(layout, position=(1.15, 1.0, 0.15)))
    with pytest.raises(ConfigError, match=r"587|0\.\.586"):
        arena_spec(dataclasses.replace(layout, tags=(TagSpec(600, (0, 1.0, 0.15), (0, -1), 0.1),)))


def test_static_preview_scene_matches_the_builder() -> None:
    preview = mujoco.MjModel.from_xml_path(str(ARENA_XML.with_name("scene.xml")))
    built = arena_spec(LAYOUTS[0]).compile()
    assert LAYOUTS[0].name == "physical"
    names = [
        preview.geom(g).name
        for g in range(preview.ngeom)
        if preview.geom_bodyid[g] == 0  # the arena's, not the included brick's
    ]
    assert len(names) >= 14 and "floor" in names
    for name in names:
        a, b = preview.geom(name), built.geom(name)
        assert np.allclose(a.pos, b.pos, atol=1e-4) and np.allclose(a.size, b.size, atol=1e-4), name
        assert (a.contype, a.conaffinity, a.type) == (b.contype, b.conaffinity, b.type), name
        assert preview.material(int(a.matid[0])).name == built.material(int(b.matid[0])).name
    assert np.allclose(preview.cam_pos, built.cam_pos, atol=1e-4)
    assert np.allclose(preview.cam_quat, built.cam_quat, atol=1e-5)
