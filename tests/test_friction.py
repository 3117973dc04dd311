"""The ground friction law (mjgear.simulation.friction), judged against Coulomb's law and the linear
frame solution of a member standing on the ground, not against MuJoCo's own friction.

* A block on the ground: pushed with less than μN it sticks, held by its bristles' elastic
  slip alone; pushed with more it slides with the acceleration (F − μN)/m of Coulomb
  friction, and the law's work is μN times the distance.
* The reference arch standing on the ground (elastic, μ 0.35): loading stiffness with the
  end sliding outward, then, unloading, the end sticking and sliding back, as the frame
  solution of :func:`mjgear.analyses.verification.frame_ground_unloading` says.
* Pushovers with friction do not ripple (issue #12: ≤ 1 % after the first 2 % of the
  stroke).
* The drop does not depend on the law's numerical regularization (its bristle stiffness).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest
from scipy.signal import savgol_filter

import mjgear
from mjgear.simulation.friction import GroundFriction
from mjgear.gear.geometry import ModelSettings
from mjgear.analyses.pushover import pushover
from mjgear.analyses.verification import (
    ARCH_FRICTION, ARCH_PUSH, REFERENCE_TUBE, VERIFICATION_ELEMENT_LENGTH, frame_end_flexibility,
    frame_ground_stiffness, frame_ground_unloading, reference_arch,
)

MU = 0.4
MASS = 2.0  # [kg]
BLOCK = f"""
<mujoco>
  <option timestep="1e-4" gravity="0 0 -9.81"/>
  <worldbody>
    <geom name="ground" type="plane" size="5 5 0.1" condim="1"/>
    <body name="block" pos="0 0 0.02">
      <joint name="x" type="slide" axis="1 0 0"/>
      <joint name="z" type="slide" axis="0 0 1"/>
      <geom type="capsule" fromto="-0.1 0 0 0.1 0 0" size="0.02" mass="{MASS}" condim="1"/>
    </body>
  </worldbody>
</mujoco>
"""


def _push_block(force: float, duration: float = 0.3):
    """Push the block along x with ``force`` [N] under the bristle law; positions,
    velocities [m, m/s] at every step and the law's work [J]."""
    model = mujoco.MjModel.from_xml_string(BLOCK)
    data = mujoco.MjData(model)
    friction = GroundFriction(model, MU)
    block = model.body("block").id
    work = 0.0
    x, v = [], []

    def callback(m, d):
        d.qfrc_applied[:] = 0.0
        friction.apply(m, d)

    mujoco.set_mjcb_control(callback)
    try:
        for _ in range(int(round(0.05 / model.opt.timestep))):  # settle onto the ground first
            mujoco.mj_step(model, data)
            friction.after_step(model, data)
        x0 = float(data.qpos[0])
        data.xfrc_applied[block, 0] = force
        for _ in range(int(round(duration / model.opt.timestep))):
            before = data.qvel.copy()
            mujoco.mj_step(model, data)
            friction.after_step(model, data)
            work -= model.opt.timestep * float(friction.qfrc @ (0.5 * (before + data.qvel)))
            x.append(float(data.qpos[0]) - x0)
            v.append(float(data.qvel[0]))
    finally:
        mujoco.set_mjcb_control(None)
    return np.array(x), np.array(v), work, friction


def test_a_block_pushed_below_mu_n_sticks():
    # F = ½ μ m g: the block moves only by the bristles' elastic slip F/Σk and comes to rest
    # (Σk: both capsule ends' bristles); tolerance 10 % of that sub-millimetre slip
    force = 0.5 * MU * MASS * 9.81
    x, v, _, friction = _push_block(force)
    stiffness = friction.stiffness[friction.active].sum()
    assert friction.active.sum() == 2
    assert abs(x[-1]) == pytest.approx(force / stiffness, rel=0.1)
    assert abs(x[-1]) < 1e-5  # real sticking: 10 µm at most
    assert np.abs(v[-100:]).max() < 1e-6


def test_a_block_pushed_beyond_mu_n_slides_as_coulomb_says():
    # F = 2 μ m g: a = (F − μ m g)/m = μ g; after 0.3 s, v = μ g t (1 %: the elastic slip
    # and the settling of the bristles at the start); the law's work is μ m g × distance
    force = 2.0 * MU * MASS * 9.81
    x, v, work, friction = _push_block(force)
    t = 0.3
    assert v[-1] == pytest.approx(MU * 9.81 * t, rel=0.01)
    assert friction.sliding[friction.active].all()
    assert work == pytest.approx(MU * MASS * 9.81 * x[-1], rel=0.01)


@pytest.fixture(scope="module")
def elastic_arch_curve():
    return pushover(reference_arch(), ARCH_PUSH, friction=ARCH_FRICTION, plastic=False, unload=True,
                    settings=ModelSettings(element_length=VERIFICATION_ELEMENT_LENGTH))


@pytest.mark.slow
def test_arch_on_the_ground_slides_out_then_sticks_and_slides_back_as_the_frame_solution(elastic_arch_curve):
    """The elastic arch pushed 4 mm on ground with μ 0.35 and unloaded. Loading: the end
    slides outward, stiffness 1/(f_vv − μ|f_uv|) (2 %, the verification's bar; measured
    −0.65 %). Unloading: the end sticks (stiffness 1/(f_vv − f_uv²/f_uu), eleven times the
    loading's) until V/V0 = (|r| − μ)/(|r| + μ) = 0.616, then slides back with 1/(f_vv +
    μ|f_uv|) (2 %; measured −0.2 %). The unloading path stays within 5 % of the stroke of
    the frame's (measured 3.6 %: in the sticking phase, whose stiffness is eleven times the
    loading's, the bristles' compliance and the contact's own show; bristles twice as
    stiff measured 1.7 %) and returns to the origin (1 % of the stroke)."""
    curve = elastic_arch_curve
    flexibility = frame_end_flexibility(reference_arch(), contact_offset=0.5 * REFERENCE_TUBE[0])
    stick, back, fraction = frame_ground_unloading(flexibility, ARCH_FRICTION)
    d, f, loading = curve.displacement, curve.force, curve.loading
    d0, f0 = d[loading][-1], f[loading][-1]
    assert f0 / d0 == pytest.approx(frame_ground_stiffness(flexibility, ARCH_FRICTION), rel=0.02)
    du, fu = d[~loading], f[~loading]
    frame = np.where(fu >= fraction * f0, d0 - (f0 - fu) / stick,
                     d0 - (1.0 - fraction) * f0 / stick - (fraction * f0 - fu) / back)
    assert np.abs(du - frame).max() < 0.05 * d0
    sliding_back = (fu < (fraction - 0.1) * f0) & (fu > 0.05 * f0)
    assert np.polyfit(du[sliding_back], fu[sliding_back], 1)[0] == pytest.approx(back, rel=0.02)
    assert abs(curve.residual_deflection) < 0.01 * d0


def _ripple(curve) -> float:
    """Largest deviation of the loading force from its smoothed curve (Savitzky–Golay, 31
    samples, cubic) after the first 2 % of the stroke, relative to the smoothed force."""
    d, f = curve.displacement[curve.loading], curve.force[curve.loading]
    keep = d > 0.02 * d.max()
    smooth = savgol_filter(f[keep], 31, 3, mode="interp")
    return float(np.max(np.abs(f[keep] - smooth) / smooth))


@pytest.mark.slow
def test_coulomb_pushovers_do_not_ripple():
    # issue #12: ≤ 1 % after the first 2 % of the stroke. Measured with this law: 0.78 %
    # (the arch, 0.25 m, plastic, at the spot 24 mm in where its end shoe rolls from two
    # contact points to one: 1.0 % without friction too) and 0.44 % (the prototype's forward
    # member on its leg ends, 0.2 m); 2.2 % and 2.1 % with MuJoCo's friction
    assert _ripple(pushover(reference_arch(), 0.25, friction=0.35, unload=False)) <= 0.01
    assert _ripple(pushover(mjgear.GearDesign.reference(), 0.2, member="forward", friction=0.35, unload=False)) <= 0.01


@pytest.mark.slow
def test_the_drop_does_not_depend_on_the_bristle_stiffness(monkeypatch, reference_drop):
    # the law's regularization: bristles half as stiff move the reference drop by 0.003 %
    # (load factor), 0.003 % (deflection) and 0.03 % (max strain); bars 0.01 %, 0.1 %, 0.1 %.
    # (10× softer: +0.009 %, +0.02 %, +0.15 %; twice as stiff: < 0.01 %.) It is Coulomb
    # friction, converged in its regularization.
    from mjgear.simulation import friction

    monkeypatch.setattr(friction, "STICK_STIFFNESS_FACTOR", 0.5 * friction.STICK_STIFFNESS_FACTOR)
    soft = mjgear.drop(mjgear.GearDesign.reference()).metrics
    m = reference_drop.metrics
    assert soft.load_factor == pytest.approx(m.load_factor, rel=1e-4)
    assert soft.deflection_fwd == pytest.approx(m.deflection_fwd, rel=1e-3)
    assert soft.max_strain == pytest.approx(m.max_strain, rel=1e-3)
    assert math.isfinite(soft.residual_deflection_fwd)
