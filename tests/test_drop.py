"""Drop simulations: the public API, physics checks (energy, impulse, symmetry, limits), errors."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

import mjgear
from mjgear.simulation.metrics import filtered_ground_force
from mjgear.simulation.cases import DropCase
from mjgear.errors import SimulationError
from mjgear.gear.geometry import ModelSettings
from mjgear.simulation.history import ENERGY_TERMS
from mjgear.units import INCH, STANDARD_GRAVITY


def test_drop_case_constructors_and_errors():
    limit = DropCase.limit_drop(8 * INCH)
    assert limit.sink_speed == pytest.approx(1.997, abs=1e-3)  # FAR 27.725: √(2 g 0.2032 m)
    reserve = DropCase.reserve_energy(13 * INCH, limit_lift_ratio=2 / 3)
    assert reserve.sink_speed == pytest.approx(math.sqrt(2 * STANDARD_GRAVITY * 1.5 * 13 * INCH), rel=1e-12)
    assert reserve.lift_ratio == pytest.approx(1.0)  # 1.5 × 2/3, capped at W
    with pytest.raises(ValueError, match=r"drop_height must be in \[0\.2032, 0\.3302\] m; got 0\.5\."):
        DropCase.limit_drop(0.5)
    with pytest.raises(ValueError, match=r"lift_ratio must be in \[0, 1\]; got 1\.01\. A rotor lift above the weight"):
        DropCase(lift_ratio=1.01)
    assert DropCase(lift_ratio=1.0).lift_ratio == 1.0  # FAR 27.727's largest: W
    assert DropCase.from_drop_height(0.5).sink_speed == pytest.approx(math.sqrt(2 * STANDARD_GRAVITY * 0.5))
    with pytest.raises(ValueError, match=r"side_speed must be in \[-40, 40\] m/s; got 41"):
        DropCase(side_speed=41.0)
    with pytest.raises(ValueError, match=r"ground_under must be one of"):
        DropCase(ground_under="middle")
    # a drift or one skid on the ground is not symmetric: the full model
    assert not DropCase(side_speed=1.0).half_model and not DropCase(ground_under="left").half_model
    with pytest.raises(ValueError, match="symmetry='half' needs a case symmetric"):
        DropCase(side_speed=1.0, symmetry="half")
    assert DropCase.from_dict(limit.to_dict()) == limit


def test_documented_example_and_exports():
    assert {"drop", "DropCase", "DropResult", "DropMetrics", "GearDesign"} <= set(mjgear.__all__)


@pytest.mark.slow
def test_energy_balance_closes(reference_drop):
    # issue bar: energy_error < 1 % for the reference drop. Measured 0.07 % since each force's
    # work is taken with the step's mean velocity (run_drop); taken with v_{n+1} (as before)
    # the contact work was short by h² fᵀM⁻¹f/2 a step, 0.60 % of the input: 0.2 % tells the two
    # apart (what remains: the springs' and gravity's energies are read from the states, their
    # work in the kinetic energy goes with the mean velocity, an O(h) ripple of a few joules)
    assert reference_drop.metrics.energy_error < 0.01
    assert reference_drop.metrics.energy_error < 0.002
    # the same bar with MuJoCo's friction, whose stiff contact impulses make the mean-velocity
    # rule matter (the callback's friction is smooth: with v_{n+1} its error is 0.03 % too)
    from mjgear.gear.geometry import ModelSettings

    stiff = mjgear.drop(reference_drop.design, reference_drop.case, settings=ModelSettings(friction_model="mujoco"))
    assert stiff.metrics.energy_error < 0.002
    # every term is there, and the welds do little work (ideal welds do none; MuJoCo's are
    # soft with a time constant of two steps: measured 0.11 % of the input at the default
    # 1.5 β step, 0.005 % at β; bound 0.2 %): the contact term is the ground's alone
    e = reference_drop.history.energy
    assert set(e) == {"input", *ENERGY_TERMS}
    assert np.abs(e["constraint"]).max() < 2e-3 * e["input"].max()


def _damper_law_work(history, design) -> np.ndarray:
    """Work dissipated by the dampers [J] from their law, F = −sign(v) min(c|v|, F_cut), on the
    recorded stroke rates alone (trapezoid in time), independent of the forces MuJoCo applied."""
    from scipy.integrate import cumulative_trapezoid

    v = history.damper_velocity
    power = np.minimum(design.damper_rate * v * v, design.damper_cutoff_force * np.abs(v)).sum(axis=1)
    return cumulative_trapezoid(power, history.time, initial=0.0)


@pytest.mark.filterwarnings("ignore::mjgear.errors.TruncatedImpactWarning")  # cut short on purpose
def test_dampers_follow_their_law_in_a_drop():
    """The first 30 ms of the reference drop with the cut-off lowered to 2.5 kN (the
    reference's 6 kN is not reached: its stroke rates stay below 0.32 m/s): the recorded
    damper force is −c v below the cut-off and −sign(v) F_cut above it (both regimes occur),
    the dampers' work never decreases, and the work MuJoCo's actuators did matches the law's
    on the recorded stroke rates (1 %: the 4.5 kHz trapezoid against the 13.6 kHz steps,
    measured 0.1 %). A damper whose sign is flipped pumps energy in and fails all three."""
    design = dataclasses.replace(mjgear.GearDesign.reference(), damper_cutoff_force=2500.0)
    history = mjgear.drop(design, DropCase(duration=0.03, unload=False)).history
    v, force = history.damper_velocity, history.damper_force
    c, cutoff = design.damper_rate, design.damper_cutoff_force
    # exact: the history records the force the callback computed from that velocity
    np.testing.assert_allclose(force, -np.sign(v) * np.minimum(c * np.abs(v), cutoff), rtol=1e-12, atol=1e-9)
    assert (c * np.abs(v) < cutoff).any() and (c * np.abs(v) > cutoff).any()
    applied = history.energy["damper"]
    # at a reversal of the stroke the step's force and mean velocity may differ in sign:
    # c v² h ≈ 12,000 · (1e-3)² · 7e-5 ≈ 1e-6 J; 1e-4 J is far below any real pumping
    assert np.diff(applied).min() > -1e-4
    law = _damper_law_work(history, design)
    assert law[-1] > 10.0  # the dampers did work: tens of joules in 30 ms
    assert applied[-1] == pytest.approx(law[-1], rel=0.01)


@pytest.mark.slow
def test_energy_balances_with_the_damper_work_from_its_law(reference_drop):
    """The balance with the dampers' work from their law on the recorded stroke rates
    instead of the work MuJoCo's actuators did (the hinge terms are the hinge law's
    already): within 0.2 % of the input at every sample (measured 0.07 %; the dampers do
    217 J of 6.8 kJ, so a damper 5 % off shows). The dissipative terms never decrease from
    one sample to the next (plastic and damper work by their laws; the structural damping
    D v_{n+1}·v_mid could dip for one step where a mode reverses, measured ≥ +1e-4 J a
    sample here)."""
    h = reference_drop.history
    e = h.energy
    law = _damper_law_work(h, reference_drop.design)
    out = sum(e[k] for k in ENERGY_TERMS if k != "damper") + law
    assert np.max(np.abs(e["input"] - out)) < 0.002 * e["input"].max()
    for dissipated in (e["plastic"], law, e["structural_damping"]):
        assert np.diff(dissipated).min() >= -1e-9 * dissipated[-1]
    assert e["plastic"][-1] > 0.1 * e["input"][0]  # the gear yielded: 891 J of 6.8 kJ measured


@pytest.mark.slow
def test_impulse_equals_the_change_of_momentum(reference_drop):
    # ∫(F_z − W_total + lift) dt = Δ(M v_z) over the impact (issue bar 0.5 %), with the
    # momentum of the whole model (fuselage and tubes)
    h = reference_drop.history
    impact = h.phase == 0
    t = h.time[impact]
    total_weight = h.total_mass * STANDARD_GRAVITY
    impulse = np.trapezoid(h.ground_force[impact] - total_weight + h.lift[impact], t)
    change = h.momentum[impact][-1] - h.momentum[impact][0]
    assert impulse == pytest.approx(change, rel=5e-3)


@pytest.mark.slow
def test_full_model_level_drop_is_symmetric(reference_drop_full):
    # the full model's left and right halves see the same strains, and the fuselage does
    # not roll (1e-6)
    h = reference_drop_full.history
    assert not h.half_model
    for prefix in ("fwd", "rear"):
        left = h.strain[:, h.hinge_member == f"{prefix}_L"].max(axis=0)
        right = h.strain[:, h.hinge_member == f"{prefix}_R"].max(axis=0)
        np.testing.assert_allclose(left, right, rtol=1e-6, atol=1e-9)
    assert np.abs(h.roll).max() < 1e-6


@pytest.mark.slow
def test_half_model_equals_the_full_model_of_a_level_drop(reference_drop, reference_drop_full):
    # the half model by symmetry (the default for a level drop) against the full model.
    # They differ in how the forward member's centre meets the plane of symmetry (a weld
    # to the carrier that holds half the centre segment, instead of to the other half) and
    # in round-off. Measured: load factor −0.01 %, deflections +0.04 %, max strain +0.05 %,
    # residuals −0.06 mm, plastic work −0.3 %. Bars: 0.1 % on load factor, deflections and
    # clearance, 0.2 % on the max strain, 0.1 mm on residuals, 0.5 % on the plastic work.
    half, full = reference_drop.metrics, reference_drop_full.metrics
    assert reference_drop.history.half_model
    for name in ("load_factor", "deflection_fwd", "deflection_rear", "clearance"):
        assert getattr(half, name) == pytest.approx(getattr(full, name), rel=1e-3), name
    assert half.max_strain == pytest.approx(full.max_strain, rel=2e-3)
    for name in ("residual_deflection_fwd", "residual_deflection_rear"):
        assert getattr(half, name) == pytest.approx(getattr(full, name), abs=1e-4), name
    h, f = reference_drop.history, reference_drop_full.history
    assert h.energy["plastic"][-1] == pytest.approx(f.energy["plastic"][-1], rel=5e-3)
    assert h.total_mass == pytest.approx(f.total_mass, rel=1e-9)  # the carrier holds half a segment
    assert h.ground_force_left == pytest.approx(h.ground_force_right, rel=1e-15)


@pytest.mark.slow
def test_reference_drop_metrics_are_physical(reference_drop):
    m = reference_drop.metrics
    h = reference_drop.history
    design = reference_drop.design
    # work–energy over the compression stroke: the ground force's work on the CG's descent
    # δ, which the efficiency states as η F_max δ, equals ½ M v₀² + (M g − L) δ for a rigid
    # body M (the whole model). Tolerance 1 %: the tubes (1.2 % of M) do not move with the
    # CG, and F is CFC 60 filtered (measured +0.15 %; +1.8 % with the drop mass alone)
    impact = h.phase == 0
    bottom = int(np.argmin(np.where(impact, h.cg_height, np.inf)))
    stroke = h.cg_height[0] - h.cg_height[bottom]
    weight = design.mass * STANDARD_GRAVITY
    absorbed = 0.5 * h.total_mass * h.sink_speed**2 + (h.total_mass * STANDARD_GRAVITY - h.lift_ratio * weight) * stroke
    peak_to_bottom = float(filtered_ground_force(h)[: bottom + 1].max())  # η's F_max
    assert m.efficiency * peak_to_bottom * stroke == pytest.approx(absorbed, rel=0.01)
    assert m.peak_ground_force == pytest.approx(peak_to_bottom, rel=1e-12)  # the peak comes before the bottom
    # between a linear spring (½) and a rectangle (1): the elastic–plastic arch's force–stroke
    # curve is concave, which puts η in [½, 1] (measured 0.56)
    assert 0.5 <= m.efficiency <= 1.0
    assert m.load_factor == pytest.approx(m.ground_load_factor + h.lift_ratio, rel=1e-12)
    # the contact's compliance stays small beside the stroke (< 5 mm, 3 % of 150 mm)
    assert 0.0 < m.peak_penetration < 0.005
    assert 0.0 < m.max_damper_force <= design.damper_cutoff_force * (1 + 1e-9)
    # the gear yielded (plastic work) and sprang back part of the way
    assert 0.0 < m.residual_deflection_fwd < m.deflection_fwd
    assert 0.0 < m.residual_deflection_rear < m.deflection_rear
    # the CFC 60 peak is the raw one's within 1 %: the raw force has no step-to-step noise
    # since the touchdown is half a step above the ground (measured +0.013 %)
    assert filtered_ground_force(h).max() == pytest.approx(h.ground_force.max(), rel=0.01)
    json.dumps(m.to_dict())  # serializable
    again = mjgear.DropMetrics.from_dict(m.to_dict())
    for name in mjgear.DropMetrics.SCALARS:
        value = getattr(m, name)
        assert getattr(again, name) == value or (math.isnan(value) and math.isnan(getattr(again, name))), name


@pytest.mark.slow
@pytest.mark.parametrize("case", [DropCase(plastic=False), DropCase(plastic=False, sink_speed=0.001, friction=0.0)],
                         ids=["2 m/s", "1 mm/s frictionless"])
def test_an_elastic_gear_leaves_no_permanent_set(case):
    """An elastic gear springs back. What is left is its own weight's sag (0.3 mm; 0.000 mm
    with gravity off in the unloaded solve), bounded by the gear's weight W_g over its
    secant stiffness k (peak ground force over the largest compression of this drop). The
    dynamic unloading (the gear standing on the ground under a lift of W) agrees with the
    static one within the unloading bar, 0.5 mm (measured ≤ 0.01 mm).

    The 1 mm/s frictionless drop once reported 5.5 mm (21 mm with a 1 s impact) and an
    energy error of 5.65–15 %: the dynamic unloading's fixed 0.07 s hold ended with the
    fuselage still bouncing on the gear (2.3 Hz, hardly damped), and the energy error was
    taken relative to the input at each instant, 8 mJ in the first 0.4 ms."""
    design = mjgear.GearDesign.reference()
    static = mjgear.drop(design, case)
    dynamic = mjgear.drop(design, dataclasses.replace(case, unloading="dynamic"))
    h, m = static.history, static.metrics
    gear_weight = (h.total_mass - design.mass) * STANDARD_GRAVITY
    stiffness = m.peak_ground_force / max(m.deflection_fwd, m.deflection_rear)
    sag = gear_weight / stiffness  # 0.2–0.6 mm
    for name in ("residual_deflection_fwd", "residual_deflection_rear"):
        assert abs(getattr(m, name)) <= sag, name
        assert getattr(dynamic.metrics, name) == pytest.approx(getattr(m, name), abs=5e-4), name
    assert m.energy_error < 0.01 and dynamic.metrics.energy_error < 0.01


def test_diverging_run_raises_simulation_error():
    # a time step far beyond the stability limit of the hinges: the run must say so
    design = mjgear.GearDesign.reference()
    with pytest.raises(SimulationError, match=r"diverged at|lost its energy balance at t = "):
        mjgear.drop(design, DropCase(timestep=1e-3, duration=0.2, unload=False))


@pytest.mark.slow
def test_reference_drop_regression(reference_drop):
    """data/reference/prototype-2700kg-drop.json (scripts/reference_drop.py, provenance inside).

    The run is deterministic and smooth in its inputs: a 1e-9 change of the tread moves the
    load factor by 1e-9 (tests/test_smoothness.py; before issue #12 the touchdown's contact
    activation and MuJoCo's skid friction moved it by 0.26 %). Tolerances: 0.1 % on ratios
    and strains, 0.1 mm on deflections, clearance, residuals and Δδ — a change of the model
    fails it, round-off of another platform or library build does not."""
    from mjgear.io import read_json, resource_path

    stored = read_json(resource_path("data", "reference", "prototype-2700kg-drop.json"))["metrics"]
    m = reference_drop.metrics
    for name in ("load_factor", "ground_load_factor", "max_strain", "strain_average", "strain_variation", "efficiency"):
        assert getattr(m, name) == pytest.approx(stored[name], rel=1e-3), name
    for name in ("deflection_fwd", "deflection_rear", "delta_deflection", "clearance",
                 "residual_deflection_fwd", "residual_deflection_rear"):
        assert getattr(m, name) == pytest.approx(stored[name], abs=1e-4), name


@pytest.mark.slow
def test_reference_prototype_meets_the_paper_constraints(reference_drop):
    # the paper's prototype at 2700 kg: every constraint holds, and its load factor lies in
    # the 3.2–3.8 g band of the paper's gears of this class (docs/design.md §5: its designs reach
    # 3.2–3.5 g; the prototype, which the optimizer improves on, may sit above them)
    m = reference_drop.metrics
    assert m.clearance >= 0.370
    assert m.delta_deflection <= 0.025
    assert m.max_strain <= 0.022
    design = mjgear.GearDesign.reference()
    assert design.tread * design.height <= 1.0
    assert 3.2 <= m.load_factor <= 3.8


@pytest.mark.slow
def test_paper_trends_with_mass(reference_drop):
    # 2025 kg: the prototype is too stiff (higher load factor); 3375 kg: too soft, the
    # clearance drops. The paper has it below its 370 mm limit at 3375 kg; with Coulomb
    # friction on the sliding skids (mjgear.simulation.friction) it sits on the limit: 371.0 mm
    # measured (363 mm with MuJoCo's own contact friction, which dissipated 35 % less)
    base = mjgear.GearDesign.reference()
    light = mjgear.drop(dataclasses.replace(base, mass=2025.0), DropCase(unload=False))
    heavy = mjgear.drop(dataclasses.replace(base, mass=3375.0), DropCase(unload=False))
    assert light.metrics.load_factor > reference_drop.metrics.load_factor
    assert heavy.metrics.clearance < reference_drop.metrics.clearance - 0.015
    assert heavy.metrics.clearance < 0.375


@pytest.mark.filterwarnings("ignore::mjgear.errors.TruncatedImpactWarning")  # cut short on purpose
@pytest.mark.slow
def test_attitude_conventions():
    # roll left side down: the left skid lands first; nose-up pitch: the tail (rear) first;
    # the recorded attitude starts at the case's angles
    design = mjgear.GearDesign.reference()
    rolled = mjgear.drop(design, DropCase(roll=math.radians(4), duration=0.03, unload=False)).history
    # the first sample is 0.2 ms after contact: the attitude has changed by < 1e-5 rad
    assert rolled.roll[0] == pytest.approx(math.radians(4), abs=1e-5)
    assert rolled.ground_force_left[:20].sum() > 10 * rolled.ground_force_right[:20].sum()
    pitched = mjgear.drop(design, DropCase(pitch=math.radians(4), duration=0.03, unload=False)).history
    assert pitched.pitch[0] == pytest.approx(math.radians(4), abs=1e-5)
    drop = pitched.attachment_height[0] - pitched.attachment_height[10]
    assert drop[2] < drop[0]  # the rear attachment is held up first: the tail touched down


def _contact_law_acceleration(r: float, v: float, a0: float) -> float:
    """MuJoCo's soft-contact dynamics of one constraint (MuJoCo docs, "Solver parameters"):
    a = (1 − d) a0 − d (b v + k d r), b = 2/(d_max τ), k = 1/(d_max² τ² ζ²), d = d(r) from solimp."""
    from mjgear.model.mjcf import CONTACT_SOLIMP, CONTACT_SOLREF

    if r >= 0.0:
        return a0
    tau, zeta = CONTACT_SOLREF
    d0, d_max, width, mid, power = CONTACT_SOLIMP
    x = min(1.0, abs(r) / width)
    y = x**power / mid ** (power - 1) if x <= mid else 1.0 - (1.0 - x) ** power / (1.0 - mid) ** (power - 1)
    d = d_max if x >= 1.0 else d0 + y * (d_max - d0)
    b, k = 2.0 / (d_max * tau), 1.0 / (d_max**2 * tau**2 * zeta**2)
    return (1.0 - d) * a0 - d * (b * v + k * d * r)


def test_rigid_gear_limit_follows_the_analytic_contact_law():
    """The rigid-gear limit: the reference gear with every gear joint removed (infinitely
    stiff), no dampers, dropped level at 2 m/s without lift. The whole helicopter is then
    one mass on the skid contacts, and its ground load follows the spring–damper ODE of
    MuJoCo's contact law (solved here with scipy). The critically damped contact jumps to
    ≈ 2 v₀/(g τ) ≈ 102 g at touchdown: a gear is what keeps real loads 30× lower.
    Tolerance 2 %: the step (5 µs ≪ τ = 4 ms) and the coupling of the ~40 contact rows
    through the one body (≈ 0.2 % on the mixing of a0) are the only differences."""
    import re

    import mujoco
    from scipy.integrate import solve_ivp

    from mjgear.model.mjcf import CONTACT_SOLREF, gear_model

    xml = gear_model(mjgear.GearDesign.reference()).xml
    xml = "\n".join(line for line in xml.splitlines() if "<joint " not in line)
    for tag in ("equality", "tendon", "actuator"):
        xml = re.sub(rf"<{tag}>.*?</{tag}>", "", xml, flags=re.S)
    xml = re.sub(r'timestep="[^"]+"', 'timestep="5e-06"', xml)
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    assert model.nv == 6  # the free fuselage only: the gear is rigid
    mujoco.mj_forward(model, data)
    lowest = min(data.geom_xpos[i, 2] - model.geom_size[i, 0] for i in range(model.ngeom) if model.geom_contype[i])
    data.qpos[2] -= lowest
    v0 = 2.0
    data.qvel[2] = -v0
    mass = float(model.body_subtreemass[model.body("fuselage").id])
    weight = mass * STANDARD_GRAVITY
    times, force, depth = [], [], []
    buffer = np.zeros(6)
    while data.time < 0.012:
        mujoco.mj_step(model, data)
        total = 0.0
        for i in range(data.ncon):
            mujoco.mj_contactForce(model, data, i, buffer)
            total += buffer[0]
        times.append(data.time)
        force.append(total)
        depth.append(-min((c.dist for c in data.contact[: data.ncon]), default=0.0))
    times, force = np.array(times), np.array(force)

    solution = solve_ivp(lambda t, s: [s[1], _contact_law_acceleration(s[0], s[1], -STANDARD_GRAVITY)],
                         (0.0, 0.012), [0.0, -v0], max_step=1e-5, rtol=1e-9, atol=1e-12, dense_output=True)
    for t in (2e-4, 5e-4, 1e-3, 2e-3, 4e-3):
        r, v = solution.sol(t)
        expected = mass * (_contact_law_acceleration(r, v, -STANDARD_GRAVITY) + STANDARD_GRAVITY) / weight
        got = force[np.searchsorted(times, t)] / weight
        assert got == pytest.approx(expected, rel=0.02), t
    tau = CONTACT_SOLREF[0]
    assert force.max() / weight == pytest.approx(1.0 + 2.0 * v0 / (STANDARD_GRAVITY * tau), rel=0.02)
    assert max(depth) == pytest.approx(-solution.sol(np.linspace(0, 0.012, 2401))[0].min(), rel=0.02)


@pytest.mark.slow
def test_halving_the_time_step_changes_the_results_by_less_than_two_percent(reference_drop):
    """Issue bar: halving the step changes load factor, deflections and max strain by < 2 %.

    The drop is chaotic through skid stick–slip: a 1e-9 change of the tread moves the load
    factor by 0.26 % and the peak moments by ≈ 0.4 %, and the max strain, on the flat
    plastic branch of the backbone, by ≈ 1 % (README). Load factor and deflections are
    compared with the β/2 run itself; the max strain with the mean of the β/2 and β/4 runs
    (measured: β 14,153 µε, β/2 13,863, β/4 14,059, 3β/4 14,188), which halves that noise
    in the reference value."""
    generated_dt = reference_drop.history.timestep
    runs = [mjgear.drop(reference_drop.design, dataclasses.replace(reference_drop.case, timestep=f * generated_dt))
            for f in (0.5, 0.25)]
    for name in ("load_factor", "deflection_fwd", "deflection_rear"):
        coarse, refined = getattr(reference_drop.metrics, name), getattr(runs[0].metrics, name)
        assert abs(coarse / refined - 1.0) < 0.02, (name, coarse, refined)
    converged = float(np.mean([r.metrics.max_strain for r in runs]))
    assert abs(reference_drop.metrics.max_strain / converged - 1.0) < 0.02, (reference_drop.metrics.max_strain, converged)


@pytest.mark.slow
def test_halving_the_element_length_changes_the_results_by_less_than_two_percent(reference_drop):
    """Issue bar: halving the element length (cross members 0.12 → 0.06 m, skids 0.8 →
    0.4 m, the sleeve-end refinement kept at 4×) changes load factor, deflections and max
    strain by < 2 %. The max strain converges through the edge recovery
    (mjgear.simulation.metrics.edge_strains); the hinges' own strains alone change by ≈ 5 % here."""
    from mjgear.gear.geometry import ModelSettings

    default = ModelSettings()
    halved = ModelSettings(element_length=0.5 * default.element_length, skid_element_length=0.5 * default.skid_element_length)
    fine = mjgear.drop(reference_drop.design, reference_drop.case, settings=halved)
    for name in ("load_factor", "deflection_fwd", "deflection_rear", "max_strain"):
        coarse, refined = getattr(reference_drop.metrics, name), getattr(fine.metrics, name)
        assert abs(coarse / refined - 1.0) < 0.02, (name, coarse, refined)


@pytest.mark.slow
def test_a_drop_that_does_not_yield_is_elastic_and_a_single_spring():
    """A 0.3 m/s frictionless drop without dampers: no hinge yields (strains ≤ 3,000 µε, the
    yield strain is ≈ 7,000), so the plastic model must give the elastic (plastic=False)
    run to round-off (measured 4e-15 in qpos, which holds rotations of ~1e-2 rad, metres
    and quaternions; bound 1e-9). Its ground load factor then matches a single spring of
    the gear's pushover stiffness k carrying the drop mass m against W − L:
    x_max = x_s + √(x_s² + m v₀²/k), x_s = (W − L)/k, n_ground = k x_max / W.
    Tolerance 3 %: the secant stiffness falls 4 % between 12 and 41 mm (a softening arch
    peaks ~2 % lower than its initial stiffness says), the tubes are 1.2 % of the mass, and
    the contact's millimetre of compliance is in series (measured −0.3 %)."""
    from mjgear.analyses.pushover import initial_stiffness, pushover

    design = dataclasses.replace(mjgear.GearDesign.reference(), damper_rate=0.0)
    case = DropCase(sink_speed=0.3, friction=0.0, duration=0.25, unload=False)
    plastic = mjgear.drop(design, case)
    elastic = mjgear.drop(design, dataclasses.replace(case, plastic=False))
    # no hinge yields: Ramberg–Osgood's 0.002 (σ/Fty)^n is a plastic strain at any stress, but
    # at σ < 0.45 Fty it dissipates 3e-11 J here, 1e-13 of the input
    assert plastic.history.energy["plastic"][-1] < 1e-9 * plastic.history.energy["input"].max()
    assert plastic.history.qpos.shape == elastic.history.qpos.shape
    np.testing.assert_allclose(plastic.history.qpos, elastic.history.qpos, rtol=0.0, atol=1e-9)
    assert plastic.metrics.load_factor == pytest.approx(elastic.metrics.load_factor, rel=1e-9)

    curve = pushover(design, 0.05, member="gear", friction=0.0, plastic=False)
    k = initial_stiffness(curve.displacement, curve.force)
    m, weight = design.mass, design.mass * STANDARD_GRAVITY
    x_s = (1.0 - case.lift_ratio) * weight / k
    x_max = x_s + math.sqrt(x_s**2 + m * case.sink_speed**2 / k)
    assert plastic.metrics.time_of_peak < 0.2  # the peak, at 0.15 s for this spring, is inside the run
    assert plastic.metrics.ground_load_factor == pytest.approx(k * x_max / weight, rel=0.03)


def _mirrored(history, name: str) -> np.ndarray:
    """The history's ``name`` with left and right swapped (the mirror image about x–z)."""
    value = getattr(history, name)
    swap = {"ground_force_left": "ground_force_right", "ground_force_right": "ground_force_left"}
    if name in swap:
        return getattr(history, swap[name])
    if name == "roll":
        return -value
    columns = {"attachment_height": [1, 0, 2], "attachment_above_skid": [1, 0, 2], "corner_height": [1, 0, 3, 2],
               "belly_height": [1, 0, 3, 2],
               "damper_force": [1, 0], "damper_velocity": [1, 0]}
    if name in columns:
        return value[:, columns[name]]
    if name in ("strain", "moment"):
        # hinges are stored member by member in arc-length order: each member's columns are
        # replaced by its mirror partner's (fwd_L ↔ fwd_R, skid_L ↔ skid_R, ...)
        member = history.hinge_member.astype(str)
        index = np.empty(member.size, dtype=int)
        for own in dict.fromkeys(member):
            partner = own.replace("_L", "_x").replace("_R", "_L").replace("_x", "_R")
            index[member == own] = np.flatnonzero(member == partner)
        return value[:, index]
    return value


@pytest.mark.slow
def test_roll_drops_mirror_each_other():
    """A roll of +5° (left side down) and −5° are mirror images: every history with left and
    right swapped, the roll with its sign flipped. The model is mirror-symmetric, so only
    the order of MuJoCo's operations (left and right bodies are different rows) separates
    the runs: measured 1e-12 relative; 1e-6 leaves room for round-off growth through the
    skids' stick–slip. Also: the drop is really asymmetric (the left skid carries more)."""
    design = mjgear.GearDesign.reference()
    newton = ModelSettings(solver="Newton")  # row-order independent (conftest.reference_drop_full)
    left_down = mjgear.drop(design, DropCase(roll=math.radians(5)), settings=newton)
    right_down = mjgear.drop(design, DropCase(roll=math.radians(-5)), settings=newton)
    a, b = left_down.history, right_down.history
    assert a.time.size == b.time.size
    for name in ("ground_force_left", "ground_force_right", "roll", "pitch", "cg_height", "attachment_height",
                 "attachment_above_skid", "corner_height", "belly_height", "damper_force", "strain", "moment"):
        got, mirrored = getattr(a, name), _mirrored(b, name)
        scale = np.abs(got).max()
        np.testing.assert_allclose(got, mirrored, rtol=1e-6, atol=1e-6 * scale, err_msg=name)
    for name in ("load_factor", "max_strain", "clearance", "deflection_fwd", "deflection_rear", "delta_deflection",
                 "energy_error"):
        assert getattr(left_down.metrics, name) == pytest.approx(getattr(right_down.metrics, name), rel=1e-6), name
    # each corner and the governing half member change sides
    for member in ("fwd", "rear"):
        for own, other in (("left", "right"), ("right", "left")):
            assert getattr(left_down.metrics, f"deflection_{member}_{own}") == pytest.approx(
                getattr(right_down.metrics, f"deflection_{member}_{other}"), rel=1e-6)
    governing = left_down.metrics.governing_member
    assert right_down.metrics.governing_member == governing[:-1] + {"L": "R", "R": "L"}[governing[-1]]
    assert a.ground_force_left.max() > 1.1 * a.ground_force_right.max()
    assert a.roll[0] == pytest.approx(math.radians(5), abs=1e-5)


@pytest.mark.slow
@pytest.mark.parametrize("case", [DropCase(pitch=math.radians(5)), DropCase(forward_speed=10.0, unload=False)],
                         ids=["pitch 5°", "forward 10 m/s"])
def test_pitched_and_forward_speed_drops_keep_energy_and_impulse(case):
    """The energy and impulse bars of the level drop hold for a pitched drop and a drop
    with 10 m/s forward speed (the skids slide: 39 kJ of friction work against 7 kJ of
    vertical energy). The energy error is taken against the vertical energy (the input less
    the forward ½ M u₀², which the friction draws on): < 0.2 % (measured 0.05 % pitched,
    0.09 % sliding; 10 % sliding before each force's work was taken with the step's mean
    velocity). ∫(F_z − W_total + L) dt = Δ(M v_z) over the impact within 0.5 % (measured
    0.17 %: trapezoid of the 4.5 kHz samples and the first sample's contact spike)."""
    design = mjgear.GearDesign.reference()
    result = mjgear.drop(design, case)
    h = result.history
    e = h.energy
    vertical = e["input"].max() - 0.5 * h.total_mass * case.forward_speed**2
    assert np.max(np.abs(e["input"] - sum(e[k] for k in ENERGY_TERMS))) < 0.002 * vertical
    impact = h.phase == 0
    impulse = np.trapezoid(h.ground_force[impact] - h.total_mass * STANDARD_GRAVITY + h.lift[impact], h.time[impact])
    change = h.momentum[impact][-1] - h.momentum[impact][0]
    assert impulse == pytest.approx(change, rel=5e-3)


@pytest.mark.slow
def test_sliding_skids_dissipate_what_coulomb_friction_says():
    """Friction from its law, independently of MuJoCo's contact forces' work: skids sliding
    at 10 m/s dissipate μ ∫ (F_L |u_L| + F_R |u_R|) dt, with F the skid's normal load and u
    its forward slip speed (from the recorded positions). The ground's recorded work must
    match within 2 %: each skid's mean speed stands for all its contacts (the skids bend and
    pitch a little), and the contacts' normal work is in the recorded term too (15 J in the
    same drop without friction). Measured +0.8 %."""
    import mujoco

    case = DropCase(forward_speed=10.0, unload=False)
    result = mjgear.drop(mjgear.GearDesign.reference(), case)
    h = result.history
    model = mujoco.MjModel.from_xml_string(result.xml)
    data = mujoco.MjData(model)
    sides = "L" if h.half_model else "LR"  # the half model's right skid is its left one
    bodies = {side: [b for b in range(model.nbody) if model.body(b).name.startswith(f"skid_{side}")] for side in sides}
    x = {side: np.empty(h.time.size) for side in sides}
    for i, q in enumerate(h.qpos):
        data.qpos[:] = q
        mujoco.mj_kinematics(model, data)
        for side in sides:
            x[side][i] = data.xipos[bodies[side], 0].mean()
    slip = {side: np.abs(np.gradient(x[side], h.time)) for side in sides}
    slip.setdefault("R", slip["L"])
    assert slip["L"].min() > 5.0  # sliding throughout (the skids slow from 10 to 8 m/s)
    coulomb = case.friction * np.trapezoid(h.ground_force_left * slip["L"] + h.ground_force_right * slip["R"], h.time)
    assert h.energy["contact"][-1] == pytest.approx(coulomb, rel=0.02)


@pytest.mark.filterwarnings("ignore::mjgear.errors.TruncatedImpactWarning")  # cut short on purpose
def test_a_result_has_a_short_repr_and_saves_its_report(tmp_path):
    """repr(DropResult) was one line of every design parameter; save_report() writes the report
    the CLI writes (without plots here: they are the CLI test's)."""
    result = mjgear.drop(mjgear.GearDesign.reference(), DropCase(duration=0.02, unload=False))
    text = repr(result)
    assert len(text) < 250 and "\n" not in text
    assert text.startswith("DropResult('prototype-2700kg', 2700 kg, sink 2 m/s: load factor ") and "landing held" in text
    from mjgear.present.report import save_report

    written = save_report(result, tmp_path / "report", plots=False)
    assert [p.name for p in written] == ["metrics.json", "history.npz", "model.xml", "history.csv", "hinge_strain.csv"]
    saved = json.loads((tmp_path / "report" / "metrics.json").read_text())
    assert mjgear.DropMetrics.from_dict(saved["metrics"]).load_factor == result.metrics.load_factor
    assert np.load(tmp_path / "report" / "history.npz")["time"].shape == result.history.time.shape
