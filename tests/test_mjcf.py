"""Generated MJCF: compiles, names everything, carries the elastic hinge law natively."""

from __future__ import annotations

import dataclasses

import mujoco
import numpy as np
import pytest

from mjgear.gear.design import GearDesign
from mjgear.gear.geometry import TubeMember
from mjgear.model.mjcf import SCENES, gear_model, member_pushover_model, template_text
from mjgear.model.modes import hinge_frequencies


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


def hinge_dofs(generated, model) -> tuple[list[int], list[int]]:
    """Joint ids and dof addresses of every hinge joint (in-plane, out-of-plane, torsion)."""
    joints = [model.joint(name) for triple in generated.hinges.joint_names for name in triple]
    return [j.id for j in joints], [int(j.dofadr[0]) for j in joints]


def test_structural_damping_is_two_zeta_over_the_first_hinge_frequency(al7075):
    """Stiffness-proportional damping C = β K gives mode i the damping ratio β ω_i / 2, so
    β = 2ζ/ω₁ puts ζ on the first mode; ω₁ here is the model's own first hinge frequency
    (K φ = ω² M φ with MuJoCo's mass matrix), not the closed form the generator uses."""
    member = TubeMember.straight(0.8, 0.0762, 0.0635, al7075)
    zeta = 0.02
    generated = member_pushover_model(member, damping_ratio=zeta)
    model = generated.compile()
    ids, dofs = hinge_dofs(generated, model)
    stiffness, damping = model.jnt_stiffness[ids], model.dof_damping[dofs]
    omega_1 = float(hinge_frequencies(generated)[0])
    # one β for every hinge joint, bending and torsion: the 9 significant digits of the MJCF
    beta = damping / stiffness
    np.testing.assert_allclose(beta, beta[0], rtol=1e-8)
    # ζ on the model's first mode: the generator takes ω₁ from the continuous cantilever,
    # 3.516 √(EI/(m L⁴)), which the 7-element hinge chain's own ω₁ undercuts by 0.6 %
    # (0.18 % at N = 20, verification case 1); 1 % bounds that
    np.testing.assert_allclose(damping, 2.0 * zeta / omega_1 * stiffness, rtol=1e-2)
    assert beta[0] * omega_1 / 2.0 == pytest.approx(zeta, rel=1e-2)


def test_joints_carry_the_elastic_hinge_stiffness_and_structural_damping(drop_model):
    model = drop_model.compile()
    discs = drop_model.discretizations
    fwd = discs["fwd_L"]
    ids = [model.joint(f"fwd_L_j{i:02d}_in").id for i in range(fwd.n_hinges)]
    np.testing.assert_allclose(model.jnt_stiffness[ids], fwd.bending_stiffness(), rtol=1e-8)
    twist = [model.joint(f"fwd_L_j{i:02d}_tw").id for i in range(fwd.n_hinges)]
    np.testing.assert_allclose(model.jnt_stiffness[twist], fwd.torsional_stiffness(), rtol=1e-8)
    # β = 2ζ/ω on the forward member's first mode as a clamped cantilever (README: "1 % on
    # the first member mode"): ω = 3.516 √(EI/(m L⁴)) with its mean hinge EI and mass per length
    ei = np.mean([fwd.member.material.youngs_modulus * s.second_moment for s in fwd.hinge_sections])
    mass_per_length = fwd.body_mass.sum() / fwd.member.length
    omega = 3.516 * np.sqrt(ei / (mass_per_length * fwd.member.length**4))
    beta = 2.0 * GearDesign().structural_damping_ratio / omega
    all_ids, dofs = hinge_dofs(drop_model, model)
    assert len(all_ids) == 3 * sum(d.n_hinges for d in discs.values())  # skids included
    # every hinge joint of every member: 9 significant digits in the MJCF
    np.testing.assert_allclose(model.dof_damping[dofs], beta * model.jnt_stiffness[all_ids], rtol=1e-8)
    axial = model.joint("fwd_L_axial")  # the forward span's axial spring, 6 digits
    assert model.dof_damping[axial.dofadr[0]] == pytest.approx(beta * model.jnt_stiffness[axial.id], rel=1e-5)


def test_mujoco_applies_the_elastic_hinge_law_natively(drop_model):
    # opened without mjgear (no control callback) a joint is the elastic hinge with its
    # damping: MuJoCo's passive force is −k θ − β k θ̇ (round-off only)
    model = drop_model.compile()
    data = mujoco.MjData(model)
    joint = model.joint("fwd_L_j03_in")
    data.qpos[joint.qposadr[0]] = 0.01  # [rad], from the unloaded reference configuration
    data.qvel[joint.dofadr[0]] = 0.5  # [rad/s]
    mujoco.mj_forward(model, data)
    k = drop_model.discretizations["fwd_L"].bending_stiffness()[3]
    c = model.dof_damping[joint.dofadr[0]]
    assert data.qfrc_passive[joint.dofadr[0]] == pytest.approx(-k * 0.01 - c * 0.5, rel=1e-8)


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
