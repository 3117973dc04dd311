"""Generated MJCF: compiles, names everything, carries the elastic hinge law natively."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from mjgear.design import GearDesign
from mjgear.geometry import TubeMember
from mjgear.mjcf import SCENES, gear_model, member_pushover_model, template_text


@pytest.fixture(scope="module")
def drop_model():
    return gear_model(GearDesign())


def test_templates_are_shipped_and_listed():
    assert set(SCENES) == {"drop", "pushover"}
    for scene in SCENES:
        assert "<mujoco" in template_text(scene)
    with pytest.raises(ValueError, match="scene must be one of 'drop', 'pushover'; got 'crash'"):
        template_text("crash")


@pytest.mark.parametrize("scene", ["drop", "pushover"])
@pytest.mark.parametrize("attachment", ["pinned", "clamped"])
def test_every_scene_compiles_and_names_its_parts(scene, attachment):
    design = dataclasses.replace(GearDesign(), attachment=attachment)
    generated = gear_model(design, scene=scene)
    model = mujoco.MjModel.from_xml_string(generated.xml)
    for triple in generated.hinges.joint_names:
        for name in triple:
            assert model.joint(name).type == mujoco.mjtJoint.mjJNT_HINGE
    for name in ("fwd_L_end", "fwd_R_end", "rear_L_end", "rear_R_end", "fwd_L_attach", "rear_attach", "rear_L_damper"):
        model.site(name)
    for name in ("fwd_center", "rear_saddle_L", "rear_saddle_R"):
        model.equality(name)
    if scene == "drop":
        for name in ("belly_0", "belly_3", "damper_top_L", "cg"):
            model.site(name)
        model.tendon("damper_L")
        model.actuator("damper_R")
        assert model.body("fuselage").mass[0] == pytest.approx(design.mass)
    assert ("fwd_L_attach" in [model.joint(i).name for i in range(model.njnt)]) == (attachment == "pinned")


def test_single_member_pushover_models_compile():
    for members in (("fwd",), ("rear",)):
        generated = gear_model(GearDesign(), scene="pushover", members=members, skids=False, dampers=False)
        model = generated.compile()
        assert model.actuator("drive").id == 0
        assert set(generated.hinges.member) == {f"{members[0]}_L", f"{members[0]}_R"}


def test_standalone_member_models_compile(al7075):
    member = TubeMember.straight(0.8, 0.0762, 0.0635, al7075)
    for load in ("dead", "ground"):
        for support in ("clamped", "pinned"):
            member_pushover_model(member, load=load, support=support).compile()
    with pytest.raises(ValueError, match="load must be one of 'dead', 'ground'"):
        member_pushover_model(member, load="wind")


def test_joints_carry_the_elastic_hinge_stiffness_and_structural_damping(drop_model):
    model = drop_model.compile()
    discs = drop_model.discretizations
    beta = drop_model.damping_coefficient
    k = discs["fwd_L"].bending_stiffness()
    ids = [model.joint(f"fwd_L_j{i:02d}_in").id for i in range(discs["fwd_L"].n_hinges)]
    np.testing.assert_allclose(model.jnt_stiffness[ids], k, rtol=1e-8)
    np.testing.assert_allclose(model.dof_damping[model.jnt_dofadr[ids]], beta * k, rtol=1e-8)
    # the same joints open in MuJoCo's viewer as an elastic gear: nothing needs mjgear
    assert np.all(model.jnt_stiffness[ids] > 0)


def test_the_model_mass_is_the_drop_mass_plus_the_tubes(drop_model):
    model = drop_model.compile()
    structure = sum(d.body_mass.sum() for d in drop_model.discretizations.values())
    assert model.body_subtreemass[model.body("fuselage").id] == pytest.approx(GearDesign().mass + structure, rel=1e-9)
    assert structure == pytest.approx(drop_model.geometry.member_mass(), rel=1e-3)


def test_reference_configuration_satisfies_the_welds_and_touches_the_ground(drop_model):
    model = drop_model.compile()
    data = mujoco.MjData(model)
    mujoco.mj_forward(model, data)
    assert data.ne == 18  # three welds
    assert np.abs(data.efc_pos[: data.ne]).max() < 1e-12
    # skids resting on the ground: lowest skid surface at z = 0
    lowest = min(data.geom_xpos[g, 2] - model.geom_size[g, 0] for g in range(model.ngeom)
                 if model.geom(g).name.startswith("skid_"))
    assert lowest == pytest.approx(0.0, abs=1e-9)
