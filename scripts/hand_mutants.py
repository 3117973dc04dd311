"""Hand-made mutants: break the physics on purpose, one change at a time, and check that the
tests catch each one (``make hand-mutants``).

Each mutant is a textual replacement in one module, applied to the working tree, tested,
then reverted (the file is restored byte for byte even on Ctrl-C). The list holds every bug
that a review of the suite found to slip through it (issue #11: the damper's sign, CFC 60's
constant and phase, the archive key's case and metrics version, the archive's order, the
plastic torque, the hinge energy's quadrature) and others of the same kind; mutmut
(``make mutants``) covers the rest. A mutant is *killed* when at least one of its tests
fails. The exit status is the number of survivors, so the script can gate a change. It
edits the working tree: run no other tests beside it.

Run: ``.venv/bin/python scripts/hand_mutants.py [NAME ...]`` (default: all).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


@dataclass(frozen=True)
class Mutant:
    name: str
    path: str
    old: str
    new: str
    tests: tuple[str, ...]  # pytest node ids or files; slow tests included where they are the killers


MUTANTS = (
    Mutant("damper pumps energy (sign flipped)", "mjgear/kernels/callback.py",
           "        f = -rate * ten_velocity[tendons[i]]",
           "        f = rate * ten_velocity[tendons[i]]",
           ("tests/test_controller.py", "tests/test_drop.py::test_dampers_follow_their_law_in_a_drop")),
    Mutant("damper cut-off doubled", "mjgear/kernels/callback.py",
           "        if f > cutoff:\n            f = cutoff\n        elif f < -cutoff:\n            f = -cutoff",
           "        if f > 2.0 * cutoff:\n            f = 2.0 * cutoff\n        elif f < -2.0 * cutoff:\n            f = -2.0 * cutoff",
           ("tests/test_controller.py", "tests/test_drop.py::test_dampers_follow_their_law_in_a_drop")),
    Mutant("plastic torque x 1.05", "mjgear/kernels/callback.py",
           "        qfrc_applied[dof_in[i]] = bending_stiffness[i] * plastic_rotation[0, i]",
           "        qfrc_applied[dof_in[i]] = 1.05 * bending_stiffness[i] * plastic_rotation[0, i]",
           ("tests/test_controller.py",)),
    Mutant("plastic torque on the elastic run too", "mjgear/kernels/callback.py",
           "    if plastic:\n        plastic_hinge_step(",
           "    if True:\n        plastic_hinge_step(",
           ("tests/test_controller.py", "tests/test_drop.py::test_a_drop_that_does_not_yield_is_elastic_and_a_single_spring")),
    Mutant("works taken with v_{n+1} (the old bookkeeping)", "mjgear/kernels/callback.py",
           "        v = 0.5 * (qvel_before[d] + qvel[d])",
           "        v = qvel[d]",
           ("tests/test_drop.py::test_energy_balance_closes",)),
    Mutant("ground contact rows counted as welds", "mjgear/kernels/callback.py",
           "    for r in range(n_welds):",
           "    for r in range(efc_force.shape[0]):",
           ("tests/test_drop.py::test_energy_balance_closes",)),
    Mutant("friction capped at 2 μN (not Coulomb)", "mjgear/kernels/friction.py",
           "        cap = mu * normal[s]",
           "        cap = 2.0 * mu * normal[s]",
           ("tests/test_friction.py::test_a_block_pushed_beyond_mu_n_slides_as_coulomb_says",)),
    Mutant("friction left out of the energy balance", "mjgear/kernels/callback.py",
           "    works[2] -= h * (power[1] - welds + power[3])",
           "    works[2] -= h * (power[1] - welds)",
           ("tests/test_drop.py::test_energy_balance_closes",)),
    Mutant("the half model's forces not mirrored", "mjgear/simulation/runner.py",
           "        self.mirror = 2.0 if self.half else 1.0",
           "        self.mirror = 1.0",
           ("tests/test_drop.py::test_half_model_equals_the_full_model_of_a_level_drop",)),
    Mutant("touchdown on the ground (no half-step gap)", "mjgear/simulation/runner.py",
           "    gap = 0.5 * case.sink_speed * float(model.opt.timestep)",
           "    gap = 0.0",
           ("tests/test_smoothness.py::test_a_1e9_change_of_the_tread_moves_the_drop_by_its_derivative_only",)),
    Mutant("static unloading ignores the plastic rotations", "mjgear/simulation/unloading.py",
           "            torque[dof_in] = law.bending_stiffness * state.plastic_rotation[0]",
           "            torque[dof_in] = 0.0 * state.plastic_rotation[0]",
           ("tests/test_drop_accuracy.py::test_static_unloading_matches_the_dynamic_one",)),
    *(Mutant(f"CFC 60 constant x {factor}", "mjgear/simulation/metrics.py",
             "wd = 2.0 * math.pi * cfc * 2.0775", f"wd = 2.0 * math.pi * cfc * 2.0775 * {factor}",
             ("tests/test_metrics_known.py",)) for factor in (1.05, 0.95, 1.10, 0.90)),
    Mutant("CFC 60 as a causal filter applied twice", "mjgear/simulation/metrics.py",
           'return filtfilt([a0, 2.0 * a0, a0], [1.0, -b1, -b2], x, padtype="odd", padlen=min(x.size - 1, 3 * 20))',
           "from scipy.signal import lfilter\n"
           "    return lfilter([a0, 2.0 * a0, a0], [1.0, -b1, -b2], lfilter([a0, 2.0 * a0, a0], [1.0, -b1, -b2], x))",
           ("tests/test_metrics_known.py",)),
    Mutant("drop case left out of the archive key", "mjgear/optimize/archive.py",
           'text = _canonical({"model": model, "design": design, "case": case, "settings": settings})',
           'text = _canonical({"model": model, "design": design, "settings": settings})',
           ("tests/test_optimize.py", "-m", "not slow")),
    Mutant("METRICS_VERSION left out of the archive key", "mjgear/optimize/evaluation.py",
           '    extra = {"metrics_version": METRICS_VERSION}',
           "    extra = {}",
           ("tests/test_optimize.py", "-m", "not slow")),
    Mutant("archive rows sorted by key", "mjgear/optimize/archive.py",
           '"SELECT key, model, design, drop_case, settings, status, message, metrics, version, sequence "\n'
           '            "FROM evaluations ORDER BY sequence"',
           '"SELECT key, model, design, drop_case, settings, status, message, metrics, version, sequence "\n'
           '            "FROM evaluations ORDER BY key"',
           ("tests/test_optimize.py", "-m", "not slow")),
    Mutant("pool results archived in reverse order", "mjgear/optimize/evaluation.py",
           "for (_, key, design, case), output in zip(missing, outputs):",
           "for (_, key, design, case), output in zip(reversed(missing), reversed(list(outputs))):",
           ("tests/test_optimize.py", "-m", "not slow")),
    Mutant("step loop: ground force from the contact frame's x axis", "mjgear/kernels/loop.py",
           "            fz = abs(efc_force[a] * frames[i, 2])",
           "            fz = abs(efc_force[a] * frames[i, 0])",
           ("tests/test_drop.py::test_impulse_equals_the_change_of_momentum",)),
    Mutant("step loop: samples of the state after the step", "mjgear/kernels/loop.py",
           "                          qpos_before, qvel_before, xipos, xquat,",
           "                          qpos, qvel, xipos, xquat,",
           ("tests/test_loop.py",)),
    Mutant("step loop: contacts' rows taken as the welds'", "mjgear/kernels/loop.py",
           "xfrc_applied, fuselage, vz_dof, read_int(data + layout[1]), efc_force,",
           "xfrc_applied, fuselage, vz_dof, read_int(data + layout[0]), efc_force,",
           ("tests/test_loop.py",)),
    Mutant("step loop: a whole step before the callback's kernel", "mjgear/kernels/loop.py",
           "        call_model_data(addresses[2], model, data)  # mj_step1\n",
           "        call_model_data(addresses[2], model, data)  # mj_step1\n"
           "        call_model_data(addresses[3], model, data)\n        call_model_data(addresses[2], model, data)\n",
           ("tests/test_loop.py",)),
    Mutant("step loop: a diverged step goes on (no stop after mj_step2)", "mjgear/kernels/loop.py",
           "        counters[0] += 1\n        if _divergence_count(data, layout) != warnings:\n            return DIVERGED",
           "        counters[0] += 1",
           ("tests/test_loop.py",)),
    Mutant("step loop: a callback left installed runs in the steps", "mjgear/simulation/runner.py",
           "        with control_callback(None):  # mj_step1 would run any callback left installed",
           "        with control_callback(mujoco.get_mjcb_control()):",
           ("tests/test_loop.py",)),
    Mutant("impact watch: early end without the unloading condition", "mjgear/kernels/loop.py",
           "    if early and compressed and t - state[WATCH_YIELDED_AT] > quiet_time \\\n"
           "            and ground_force < unloaded_fraction * state[WATCH_PEAK_FORCE]:",
           "    if early and compressed and t - state[WATCH_YIELDED_AT] > quiet_time:",
           ("tests/test_loop.py",)),
    Mutant("landing failure: the strain compared with the table's first point", "mjgear/simulation/metrics.py",
           "    failure_strain = history.backbone_strain[:, -1]",
           "    failure_strain = history.backbone_strain[:, 1]",
           ("tests/test_metrics_known.py",)),
    Mutant("a failed landing counted as a normal evaluation", "mjgear/optimize/evaluation.py",
           "    failed += [f\"landing failed: {e.metrics['failure']}\" for e in evaluations if e.ok and e.metrics and e.metrics.get(\"failure\")]",
           "",
           ("tests/test_optimize.py", "-m", "not slow")),
    Mutant("energy error relative to the input at each instant", "mjgear/simulation/history.py",
           '    return float(np.max(np.abs(e["input"] - out)) / energy_scale(float(np.max(e["input"])), history.weight))',
           '    return float(np.max(np.abs(e["input"] - out) / np.maximum(e["input"], 1e-12)))',
           ("tests/test_metrics_known.py",)),
    Mutant("dynamic unloading: a fixed hold, settled or not", "mjgear/simulation/runner.py",
           "UNLOAD_MAX_HOLD = 2.0", "UNLOAD_MAX_HOLD = UNLOAD_HOLD",
           ("tests/test_drop.py::test_an_elastic_gear_leaves_no_permanent_set",)),
    Mutant("hinge plastic work: rectangle for trapezoid inside a segment", "mjgear/structure/hinge.py",
           "plastic = self.work_table[rows, j] + 0.5 * (alpha - alpha_j) * (m_j + m)",
           "plastic = self.work_table[rows, j] + (alpha - alpha_j) * m_j",
           ("tests/test_hinge.py",)),
    Mutant("trust region: the viability model ignored", "mjgear/optimize/trust_region.py",
           "        viability = (self.viability.predict(points)[0] if self.viability is not None else np.ones(len(points)))",
           "        viability = np.ones(len(points))",
           ("tests/test_trust_region.py::test_failed_drops_are_a_hidden_constraint",)),
    Mutant("trust region: every step accepted (no ratio test)", "mjgear/optimize/trust_region.py",
           "    if ratio >= ACCEPT_RATIO:", "    if True:",
           ("tests/test_trust_region.py",)),
    Mutant("recommendation: the luckiest drop, not the posterior mean", "mjgear/optimize/trust_region.py",
           "    order = np.argsort(mean, kind=\"stable\")",
           "    order = np.argsort([d.objective for d in feasible], kind=\"stable\")",
           ("tests/test_trust_region.py::test_the_recommendation_is_by_posterior_mean_not_the_luckiest_drop",)),
    Mutant("rounded design written unchecked (no repair of the geometry bound)", "mjgear/optimize/trust_region.py",
           "        if shortfall(other) < shortfall(rounded):", "        if False:",
           ("tests/test_trust_region.py::test_rounding_of_the_recommended_design",)),
    # issue #15 (in part): a member on its own supports
    Mutant("supported pushover: the drive's hinge at the body origin, not the drive point", "mjgear/model/mjcf.py",
           "for line in _dof_joints(driven, \"driver\", free, springs, pos=drive_point - root_origin))",
           "for line in _dof_joints(driven, \"driver\", free, springs))",
           ("tests/test_supports.py",)),
    Mutant("supported pushover: a pin's connect anchored in the member's frame", "mjgear/model/mjcf.py",
           "body2=\"{name}\" anchor=\"0 0 0\"/>'",
           "body2=\"{name}\" anchor=\"{_v(point - origin)}\"/>'",
           ("tests/test_supports.py",)),
    Mutant("supported pushover: inward hinges' moments not turned", "mjgear/analyses/pushover.py",
           "drive.moment_sign * controller.bending_moment(data)",
           "controller.bending_moment(data)",
           ("tests/test_supports.py",)),
    Mutant("supported pushover: an elastic support's stiffness lost (the dof left free)", "mjgear/model/mjcf.py",
           "f'stiffness=\"{springs.get(dof, 0.0):.9g}\" damping=\"0\" armature=\"0.01\"/>')",
           "f'stiffness=\"{0.0:.9g}\" damping=\"0\" armature=\"0.01\"/>')",
           ("tests/test_supports.py",)),
    Mutant("pushover: stop_strain ignored", "mjgear/analyses/pushover.py",
           "or (stop_strain is not None and latest[3] >= stop_strain)",
           "or False",
           ("tests/test_supports.py",)),
    Mutant("tangent stiffness without the damping offset", "mjgear/analyses/pushover.py",
           "    basis = np.column_stack([np.ones_like(d), d, d * d])\n    (_, k, _), *_ = np.linalg.lstsq(basis, f, rcond=None)",
           "    basis = np.column_stack([d, d * d])\n    (k, _), *_ = np.linalg.lstsq(basis, f, rcond=None)",
           ("tests/test_supports.py",)),
    # issue #14: asymmetric landings and the certification run
    Mutant("strain distributions of the left halves only (the old metrics)", "mjgear/simulation/metrics.py",
           "    max_strain, governing_member, max_strain_arc_length = _largest_strain(history, edges, peak_strain)",
           "    max_strain, governing_member, max_strain_arc_length = max((float(e.max()), m, 0.0) for m, (s, e) in distributions.items() if m.endswith('_L'))",
           ("tests/test_asymmetric.py",)),
    Mutant("corner heights along the world's vertical, not the fuselage's", "mjgear/simulation/runner.py",
           "        up = data.xmat[self.fuselage].reshape(3, 3)[:, 2]",
           "        up = np.array([0.0, 0.0, 1.0])",
           ("tests/test_asymmetric.py::test_corner_heights_are_measured_in_the_fuselage_frame",)),
    Mutant("Δδ of the mean of both sides", "mjgear/simulation/metrics.py",
           "        delta_deflection=float(np.abs(deflection[:, [0, 1]] - deflection[:, [2, 3]]).max()),",
           "        delta_deflection=float(np.abs(deflection[:, [0, 1]].mean(axis=1) - deflection[:, [2, 3]].mean(axis=1)).max()),",
           ("tests/test_metrics_known.py",)),
    Mutant("member deflection the mean of its corners", "mjgear/simulation/metrics.py",
           "        deflection_rear=max(corner[\"rear_left\"], corner[\"rear_right\"]),",
           "        deflection_rear=0.5 * (corner[\"rear_left\"] + corner[\"rear_right\"]),",
           ("tests/test_metrics_known.py",)),
    Mutant("reserve-energy lift the limit drop's, not 1.5 ×", "mjgear/certify/certification.py",
           "    lift = 1.5 * settings.limit_lift_ratio  #",
           "    lift = 1.0 * settings.limit_lift_ratio  #",
           ("tests/test_certification.py",)),
    Mutant("reserve-energy height 1.5 × the sink speed instead", "mjgear/certify/certification.py",
           "        case = DropCase(sink_speed=_sink_speed(height), lift_ratio=lift,",
           "        case = DropCase(sink_speed=1.5 * _sink_speed(settings.limit_drop_height), lift_ratio=lift,",
           ("tests/test_certification.py",)),
    Mutant("side loads one way only", "mjgear/certify/certification.py",
           "                 case=DropCase(**common, friction=SIDE_RATIO, side_speed=-SIDE_SPEED),",
           "                 case=DropCase(**common, friction=SIDE_RATIO, side_speed=SIDE_SPEED),",
           ("tests/test_certification.py",)),
    Mutant("one-skid mass factor without the roll inertia's half", "mjgear/certify/certification.py",
           "    return 0.5 * (1.0 + design.mass * y**2 / design.inertia_xx)",
           "    return 1.0 + design.mass * y**2 / design.inertia_xx",
           ("tests/test_certification.py",)),
    Mutant("one-skid search: a falling reaction read as the capacity (a review's find)", "mjgear/certify/certification.py",
           "            if slope * k1 > ONE_SKID_TOLERANCE * p1:  # the reaction still grows with the mass\n"
           "                k = runs[-1][0] + (target - runs[-1][1]) / slope\n            elif not above:",
           "            if runs[-1][1] > runs[-2][1]:  # the reaction still grows with the mass\n"
           "                k = runs[-1][0] + (target - runs[-1][1]) / slope\n            elif True:",
           ("tests/test_certification.py",)),
    Mutant("side speed not applied (a level drop)", "mjgear/simulation/runner.py",
           "        data.qvel[sensors.fuselage_dof[1]] = case.side_speed",
           "        pass",
           ("tests/test_certification.py::test_sliding_landings_load_the_ground_by_the_rules_ratio",)),
    Mutant("critical attitude the smallest strain", "mjgear/certify/certification.py",
           "    worst = max(outcomes, key=lambda o: (o.metrics.failed, o.metrics.max_strain, o.metrics.load_factor))",
           "    worst = min(outcomes, key=lambda o: (o.metrics.failed, o.metrics.max_strain, o.metrics.load_factor))",
           ("tests/test_certification.py::test_certify_runs_every_case_and_says_which_fail",)),
    Mutant("a failed landing passes its case", "mjgear/certify/certification.py",
           "        return not self.metrics.failed and all(c.passed for c in self.checks)",
           "        return all(c.passed for c in self.checks)",
           ("tests/test_certification.py",)),
    # issue #15: decks, the member drop, supports at short elements, curves past ε_u
    Mutant("an axially free attachment keeps its axial stiffness", "mjgear/model/mjcf.py",
           '    k_axial = 0.0 if attachment == "pinned_axially_free" else 1.0 / compliance',
           "    k_axial = 0.0 if False else 1.0 / compliance",
           ("tests/test_deck.py",)),
    Mutant("the rear attachment always pinned", "mjgear/model/mjcf.py",
           '    pinned = geometry.attachments["rear"] == "pinned" and not symmetric',
           "    pinned = not symmetric",
           ("tests/test_mjcf.py", "tests/test_deck.py")),
    Mutant("a bend's tangent length r tan θ instead of r tan θ/2", "mjgear/gear/deck.py",
           "    tangents = [r * math.tan(0.5 * abs(t)) for r, t in zip(radii, turns)]",
           "    tangents = [r * math.tan(abs(t)) for r, t in zip(radii, turns)]",
           ("tests/test_deck.py",)),
    Mutant("degrees read with 57 per radian", "mjgear/gear/deck.py",
           'ANGLE_UNITS: dict[str, float] = {"deg": math.pi / 180.0, "rad": 1.0}',
           'ANGLE_UNITS: dict[str, float] = {"deg": 1.0 / 57.0, "rad": 1.0}',
           ("tests/test_deck.py",)),
    Mutant("new parameter values not applied", "mjgear/gear/deck.py",
           "        values.update({n: float(v) for n, v in zip(names, np.asarray(x, dtype=float))})",
           "        pass",
           ("tests/test_deck.py",)),
    Mutant("a deck problem keeps the design's tread × height limit", "mjgear/optimize/problem.py",
           "        constraints = tuple(c for c in constraints if c.metric)",
           "        pass",
           ("tests/test_deck.py",)),
    Mutant("member drop: no lift on the mass", "mjgear/analyses/member_drop.py",
           "        data.xfrc_applied[self.driver, 2] = lift_ratio * self.weight",
           "        data.xfrc_applied[self.driver, 2] = 0.0 * self.weight",
           ("tests/test_member_drop.py",)),
    Mutant("member drop: the damping's work not booked", "mjgear/analyses/member_drop.py",
           "        works[\"damping\"] += dt * float((model.dof_damping * data.qvel) @ v_mid)",
           "        works[\"damping\"] += 0.0",
           ("tests/test_member_drop.py",)),
    Mutant("member drop: the impact ends at the deepest point (no rebound)", "mjgear/analyses/member_drop.py",
           "            rising |= speed_down < 0.0 and force > 0.0",
           "            rising |= speed_down < 0.0 and force > 0.0\n            if rising:\n                return",
           ("tests/test_member_drop.py",)),
    Mutant("member drop: the residual read under the mass's weight", "mjgear/analyses/member_drop.py",
           "            data.xfrc_applied[self.driver, 2] = lift0 + w * w * (3.0 - 2.0 * w) * (self.weight - lift0)",
           "            data.xfrc_applied[self.driver, 2] = lift0",
           ("tests/test_member_drop.py",)),
    Mutant("member drop: the residual read after a fixed hold (not once settled)", "mjgear/analyses/member_drop.py",
           "            if w >= 1.0 and len(recent) == window and max(recent) - min(recent) < SETTLED_SPREAD:",
           "            if data.time - t0 >= 2.0 * UNLOAD_TIME:",
           ("tests/test_member_drop.py",)),
    Mutant("a pinned span's axial stiffness from the section at the attachment only", "mjgear/model/mjcf.py",
           "    compliance = float(np.sum(ds / areas)) / disc.member.material.youngs_modulus",
           "    compliance = s_root / areas[-1] / disc.member.material.youngs_modulus",
           ("tests/test_deck.py",)),
    Mutant("a deck changed in code written from its stale source", "mjgear/gear/deck.py",
           "        if not _same_deck(GearDeck.from_dict(data, source=f\"deck {self.name!r}\"), self):",
           "        if False:",
           ("tests/test_deck.py",)),
    Mutant("two supports holding x lock the chain (no axial compliance between them)", "mjgear/model/mjcf.py",
           "    supports = _with_axial_compliance(member, supports, horizontal)\n",
           "    supports = list(supports)\n",
           ("tests/test_supports.py",)),
    Mutant("a curved span between two x supports gets the axial spring too", "mjgear/model/mjcf.py",
           "            continue  # not a straight span along x: it does not lock",
           "            pass  # not a straight span along x: it does not lock",
           ("tests/test_supports.py",)),
    Mutant("a fuselage mass given as an expression frozen to its number", "mjgear/gear/deck.py",
           '        if changed(fuselage["mass"], self.mass):',
           "    if True:",
           ("tests/test_deck.py",)),
    Mutant("a pushover ignores MuJoCo's divergence warnings", "mjgear/analyses/pushover.py",
           "        if mujoco_diverged(data):  # MuJoCo has reset the state: what follows would be garbage",
           "        if False:  # MuJoCo has reset the state: what follows would be garbage",
           ("tests/test_supports.py",)),
    Mutant("stress_beyond_ultimate 'continue' still capped", "mjgear/structure/materials.py",
           '        if self.stress_beyond_ultimate == "cap":',
           "        if True:",
           ("tests/test_materials.py",)),
    Mutant("n alone: no warning that the curve ends at ε_u", "mjgear/structure/materials.py",
           "            warnings.warn(",
           "            (lambda *a, **k: None)(",
           ("tests/test_materials.py",)),
)


def _drop_bytecode(path: Path) -> None:
    """Remove the module's cached bytecode: a mutant of the same size written within the
    same second as the original would otherwise be served from the stale .pyc."""
    for cached in (path.parent / "__pycache__").glob(f"{path.stem}.*.pyc"):
        cached.unlink(missing_ok=True)


def run(mutant: Mutant) -> tuple[bool, float, str]:
    """Apply, test, revert. Returns (killed, seconds, the last line pytest printed)."""
    path = REPO / mutant.path
    original = path.read_bytes()
    text = original.decode("utf-8")
    if text.count(mutant.old) != 1:
        raise SystemExit(f"mutant {mutant.name!r}: its target text occurs {text.count(mutant.old)} times in {mutant.path}")
    start = time.perf_counter()
    try:
        path.write_text(text.replace(mutant.old, mutant.new), encoding="utf-8")
        _drop_bytecode(path)
        result = subprocess.run([sys.executable, "-B", "-m", "pytest", "-q", "-x", "-p", "no:cacheprovider", *mutant.tests],
                                cwd=REPO, capture_output=True, text=True, timeout=1800,
                                env={**os.environ, "PYTHONDONTWRITEBYTECODE": "1"})
    finally:
        path.write_bytes(original)
        _drop_bytecode(path)
    lines = [line for line in result.stdout.splitlines() if line.strip()]
    return result.returncode != 0, time.perf_counter() - start, lines[-1] if lines else ""


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("names", nargs="*", help="substrings of mutant names to run (default: all)")
    args = parser.parse_args(argv)
    chosen = [m for m in MUTANTS if not args.names or any(n in m.name for n in args.names)]
    survivors = 0
    for mutant in chosen:
        killed, seconds, last = run(mutant)
        survivors += not killed
        print(f"{'killed  ' if killed else 'SURVIVED'} {seconds:6.1f} s  {mutant.name}  [{last}]", flush=True)
    print(f"{len(chosen) - survivors} of {len(chosen)} hand-made mutants killed")
    return survivors


if __name__ == "__main__":
    sys.exit(main())
