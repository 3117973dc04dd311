"""The drop's control callback on a compiled gear model: the torques and forces it applies.

These check the callback against the laws it implements, independently of the callback's
own arithmetic: the plastic hinge torque against the section's backbone (a monotonic jump
from the virgin state lands on it), the damper force against F = −sign(v) min(c|v|, F_cut)
and, through MuJoCo's actuator, the generalized force that force produces.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from mjgear.gear.design import GearDesign
from mjgear.model.mjcf import gear_model
from mjgear.simulation.controller import DropController, control_callback
from mjgear.structure.plastic_zone import gradient_nodes


@pytest.fixture(scope="module")
def compiled():
    design = GearDesign.reference()
    generated = gear_model(design, scene="drop")
    return design, generated, generated.compile()


def _controller(compiled, *, plastic: bool = True):
    design, generated, model = compiled
    data = mujoco.MjData(model)
    controller = DropController(model, generated, rate=design.damper_rate, cutoff=design.damper_cutoff_force,
                                plastic=plastic)
    return design, model, data, controller


def _bend_hinges(model, data, controller, rotation_in: np.ndarray, rotation_out: np.ndarray) -> None:
    data.qpos[controller.addresses.qpos[0]] = rotation_in
    data.qpos[controller.addresses.qpos[1]] = rotation_out


def test_plastic_torque_is_the_backbone_complement(compiled):
    """From the virgin state, one jump to a rotation θ beyond yield lands on the backbone:
    the hinge moment is B(|θ|) along θ, so the joint torque −k θ (native spring) plus the
    callback's k θ_p must equal −B(|θ|) θ/|θ|. Rotations span the elastic range to 90 % of the table over the
    hinges, in both bending planes. Tolerance 1e-9 relative: the table is interpolated
    linearly by both the law and B(θ) (same nodes), the rest is round-off."""
    design, model, data, controller = _controller(compiled)
    law = controller.law
    n = law.n_hinges
    fraction = np.geomspace(1e-3, 0.9, n)  # of the table's rotation range: elastic to deep plastic
    magnitude = fraction * law.failure_rotation
    direction = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    rotation = np.vstack([magnitude * np.cos(direction), magnitude * np.sin(direction)])
    _bend_hinges(model, data, controller, rotation[0], rotation[1])
    controller(model, data)
    # the law's table at the virgin state's gradient (r = 0): for a hinge of one section the
    # midpoint backbone; where the element's ends differ (tapers, sleeve ends) their sections'
    # plastic curvature too (mjgear.structure.plastic_zone)
    middle = int(np.flatnonzero(gradient_nodes(law.gradient_table.shape[1]) == 0.0)[0])
    grid = np.arange(law.n_points)[None, :] * law.rotation_step[:, None]
    alpha = np.array([np.interp(m, g, t) for m, g, t in zip(magnitude, grid, law.gradient_table[:, middle])])
    backbone = law.bending_stiffness * (magnitude - alpha)
    expected_moment = backbone * rotation / magnitude
    k = law.bending_stiffness
    applied = np.vstack([data.qfrc_applied[controller.addresses.dof[0]], data.qfrc_applied[controller.addresses.dof[1]]])
    np.testing.assert_allclose(-k * rotation + applied, -expected_moment, rtol=1e-9, atol=1e-9 * backbone.max())
    # the law's own split: elastic where the backbone is still k θ (its first, elastic
    # segment), plastic beyond; both branches must be exercised
    elastic = backbone >= k * magnitude * (1.0 - 1e-12)
    assert 0 < elastic.sum() < n
    # an elastic hinge gets no callback torque but round-off (its spring is MuJoCo's): the
    # law's return leaves θ_p ~ 1e-19 rad there, 1e-15 of the elastic moment
    applied_magnitude = np.hypot(applied[0], applied[1])
    assert np.all(applied_magnitude[elastic] <= 1e-12 * (k * magnitude)[elastic])
    assert np.all(applied_magnitude[~elastic] > 0.0)  # Ramberg–Osgood: from 7e-9 N·m just past the elastic segment
    # the torsion joints are left to MuJoCo's native spring
    np.testing.assert_array_equal(data.qfrc_applied[controller.addresses.dof[2]], 0.0)


def test_elastic_controller_applies_nothing(compiled):
    design, model, data, controller = _controller(compiled, plastic=False)
    law = controller.law
    _bend_hinges(model, data, controller, 0.9 * law.failure_rotation, 0.0 * law.failure_rotation)
    controller(model, data)
    np.testing.assert_array_equal(data.qfrc_applied, 0.0)


@pytest.mark.parametrize("stroke_rate", [0.1, 0.3, 1.5])  # [m/s]; c = 12,000 N·s/m: 1.2, 3.6 kN, cut at 6 kN
def test_damper_force_follows_its_law_and_resists_the_stroke(compiled, stroke_rate):
    """F = −sign(v) min(c|v|, F_cut) along the tendon, and MuJoCo applies exactly that
    force: qfrc_actuator = J_tendonᵀ F. The power F·v is ≤ 0 (a damper only dissipates).
    Tolerance 1e-9 relative on the force (one multiplication and a clip); the generalized
    force is compared with a finite-difference tendon Jacobian."""
    design, model, data, controller = _controller(compiled)
    rng = np.random.default_rng(0)
    data.qvel[:] = rng.normal(size=model.nv)
    mujoco.mj_forward(model, data)
    tendons = controller.damper_tendons
    assert tendons.size == 2
    data.qvel[:] *= stroke_rate / np.abs(data.ten_velocity[tendons]).max()
    with control_callback(controller):
        mujoco.mj_forward(model, data)  # runs the callback on the new velocities
    v = data.ten_velocity[tendons]
    c, cutoff = design.damper_rate, design.damper_cutoff_force
    expected = -np.sign(v) * np.minimum(c * np.abs(v), cutoff)
    np.testing.assert_allclose(controller.damper_force, expected, rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(data.actuator_force[controller.damper_actuators], expected, rtol=1e-9, atol=1e-9)
    jacobian = np.array([_tendon_jacobian(model, data, tendon) for tendon in tendons])
    # the difference quotient's round-off, 1e-16 · 0.5 m / 1e-7, is 5e-10 per entry: 1e-6 F_cut
    np.testing.assert_allclose(data.qfrc_actuator, jacobian.T @ expected, rtol=1e-6, atol=1e-6 * cutoff)
    # a damper only dissipates: the force MuJoCo applies opposes the stroke
    assert np.all(data.actuator_force[controller.damper_actuators] * v <= 0.0)
    if c * stroke_rate > cutoff:  # saturated
        assert np.abs(data.actuator_force[controller.damper_actuators]).max() == pytest.approx(cutoff, rel=1e-12)


def _tendon_jacobian(model: mujoco.MjModel, data: mujoco.MjData, tendon: int) -> np.ndarray:
    """Row ``tendon`` of ∂(tendon length)/∂q, dense, from a central difference of the
    tendon length along every dof (independent of MuJoCo's stored ten_J)."""
    qpos0 = data.qpos.copy()
    row = np.zeros(model.nv)
    eps = 1e-7
    probe = mujoco.MjData(model)
    for dof in range(model.nv):
        lengths = []
        for sign in (1.0, -1.0):
            step = np.zeros(model.nv)
            step[dof] = sign * eps
            probe.qpos[:] = qpos0
            mujoco.mj_integratePos(model, probe.qpos, step, 1.0)
            mujoco.mj_kinematics(model, probe)
            mujoco.mj_comPos(model, probe)
            mujoco.mj_tendon(model, probe)
            lengths.append(float(probe.ten_length[tendon]))
        row[dof] = (lengths[0] - lengths[1]) / (2.0 * eps)
    return row
