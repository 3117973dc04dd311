"""The package's extension points (issue #26), each used as a user would: a metric added in one
place (:func:`mjgear.simulation.metrics.register_metric`) reaches the drop's metrics, their
files, the mesh study, a problem's constraints and the archive's keys; an optimization method
added in one place (:func:`mjgear.optimize.methods.register_method`) runs through
:func:`mjgear.optimize.run.optimize` with its archive, budget, progress and result; a material
law (:func:`mjgear.structure.materials.register_material_law`) reaches the moment–curvature
curves, the library and the decks; a landing condition
(:func:`mjgear.certify.certification.register_landing_condition`) is planned, run, judged and
quoted by ``certify``."""

from __future__ import annotations

import concurrent.futures
import dataclasses
import multiprocessing

import numpy as np
import pytest

import mjgear
from mjgear.optimize.archive import Archive
from mjgear.optimize.evaluation import Evaluator, archive_key
from mjgear.optimize.problem import Constraint, Problem
from mjgear.simulation.metrics import (DropMetrics, MetricDefinition, metric_names, register_metric,
                                       registered_metrics, unregister_metric)


def peak_force_per_mass(history, metrics) -> float:
    """The toy metric: the filtered peak ground force per kilogram of the whole dropped mass [N/kg]."""
    return metrics.peak_ground_force / history.total_mass


TOY = MetricDefinition("peak_force_per_mass", peak_force_per_mass, unit="N/kg",
                       description="filtered peak ground force per kg of the dropped mass")


@pytest.fixture
def toy_metric():
    register_metric(TOY)
    yield TOY
    unregister_metric(TOY.name)


@pytest.fixture(scope="module")
def prototype_drop():
    return mjgear.drop(mjgear.GearDesign())


def test_a_registered_metric_is_in_every_drops_metrics_and_their_files(toy_metric, prototype_drop):
    """Registered once, the metric is computed with the others: on the prototype's drop it is
    the filtered peak force over the dropped mass, i.e. (n − L)·g·W/(m g) = ground load factor ×
    weight / mass (to round-off: the same numbers)."""
    history = prototype_drop.history
    metrics = mjgear.simulation.metrics.compute_metrics(history)
    value = metrics.value("peak_force_per_mass")
    assert value == metrics.derived["peak_force_per_mass"]
    assert value == pytest.approx(metrics.ground_load_factor * history.weight / history.total_mass, rel=1e-12)
    assert 20.0 < value < 60.0  # ≈ 3 g of ground load on a gear a little heavier than its weight
    again = DropMetrics.from_dict(metrics.to_dict())  # metrics.json and the archive keep it
    assert again.value("peak_force_per_mass") == value
    assert "peak_force_per_mass" in metric_names()


def test_without_a_registered_metric_nothing_changes(prototype_drop):
    """No registration, no trace: the metrics' dictionary and the archive's keys are as before."""
    assert registered_metrics() == ()
    metrics = prototype_drop.metrics
    assert metrics.derived == {} and "derived" not in metrics.to_dict()
    with pytest.raises(KeyError, match="no metric 'peak_force_per_mass'"):
        metrics.value("peak_force_per_mass")


def test_a_registered_metric_can_constrain_a_problem_and_keys_its_drops(toy_metric, tmp_path):
    """A problem constrains the new metric by name; the Evaluator's drop computes it and
    the margin follows from it; the archive key names it, so a drop archived before the
    registration is not taken for one with it."""
    design = mjgear.GearDesign()
    problem = Problem(name="toy", start=design, variables=("tread",), lower=np.array([2.0]), upper=np.array([2.6]),
                      constraints=(Constraint(metric="peak_force_per_mass", upper=40.0),))
    with Archive(tmp_path / "archive.sqlite") as archive:
        result = Evaluator(problem, archive).evaluate([problem.x0])[0]
    assert result.ok, result.message
    value = result.evaluations[0].value("peak_force_per_mass")
    assert np.isfinite(value)
    assert result.margins[0] == pytest.approx((40.0 - value) / 40.0, rel=1e-12)
    keyed = archive_key("drop", design.to_dict(), problem.cases[0].to_dict(), dataclasses.asdict(problem.settings))
    unregister_metric(TOY.name)
    plain = archive_key("drop", design.to_dict(), problem.cases[0].to_dict(), dataclasses.asdict(problem.settings))
    assert keyed != plain
    with pytest.raises(ValueError, match="unknown metric 'peak_force_per_mass'"):
        Problem(name="toy", start=design, variables=("tread",), lower=np.array([2.0]), upper=np.array([2.6]),
                constraints=(Constraint(metric="peak_force_per_mass", upper=40.0),))


def test_a_metric_definition_is_checked():
    with pytest.raises(ValueError, match="built-in metric"):
        MetricDefinition("load_factor", peak_force_per_mass)
    with pytest.raises(ValueError, match="identifier"):
        MetricDefinition("peak force", peak_force_per_mass)
    with pytest.raises(TypeError, match="MetricDefinition"):
        register_metric("peak_force_per_mass")
    register_metric(TOY)
    try:
        register_metric(TOY)  # the same twice: a no-op
        with pytest.raises(ValueError, match="registered already"):
            register_metric(MetricDefinition("peak_force_per_mass", peak_force_per_mass, unit="N"))
    finally:
        unregister_metric(TOY.name)


@pytest.mark.slow
def test_a_registered_metric_travels_to_worker_processes(toy_metric, tmp_path):
    """The Evaluator's workers (a fresh forkserver process knows no registration) get the
    definition with each evaluation and compute it: the same value as in-process."""
    design = mjgear.GearDesign()
    problem = Problem(name="toy", start=design, variables=("tread",), lower=np.array([2.0]), upper=np.array([2.6]),
                      constraints=(Constraint(metric="peak_force_per_mass", upper=40.0),))
    context = multiprocessing.get_context("forkserver")
    with concurrent.futures.ProcessPoolExecutor(1, mp_context=context) as pool, \
            Archive(tmp_path / "pool.sqlite") as archive:
        pooled = Evaluator(problem, archive, executor=pool).evaluate([problem.x0])[0]
    with Archive(tmp_path / "local.sqlite") as archive:
        local = Evaluator(problem, archive).evaluate([problem.x0])[0]
    assert pooled.ok, pooled.message
    assert pooled.evaluations[0].value("peak_force_per_mass") == local.evaluations[0].value("peak_force_per_mass")


# --------------------------------------------------------------------------- a method of one's own
def random_search(run) -> None:
    """The toy method: the start, then uniform random points of the unit box until the budget ends it."""
    rng = np.random.default_rng(run.problem.optimizer.seed)
    run.set_stage("start")
    run.evaluate([run.problem.to_unit(run.problem.x0)])
    run.set_stage("random")
    while True:
        run.evaluate([rng.random(run.problem.dimension)])
        run.notify()


def test_a_registered_method_runs_through_optimize(tmp_path):
    """The toy method, entered once in the table, is named by the problem and run by
    ``optimize``: it spends the budget (its plan), the archive holds its drops, and the
    result is the best feasible design it evaluated (the analytic stand-in: feasible iff
    height ≥ 0.37 m and tread × height ≤ 1 m²)."""
    from mjgear.optimize.methods import Method, method_names, register_method, unregister_method
    from mjgear.optimize.problem import problem_from_dict
    from mjgear.optimize.run import optimize, planned_evaluations

    register_method(Method("random", random_search, lambda problem: problem.optimizer.max_drops, "toy random search"))
    try:
        assert "random" in method_names()
        problem = problem_from_dict({"name": "toy", "model": "analytic", "formulation": "n_min",
                                     "variables": {"names": ["tread", "height"]},
                                     "optimizer": {"method": "random", "max_drops": 25, "seed": 3}})
        assert planned_evaluations(problem) == 25
        result = optimize(problem, run_dir=tmp_path, workers=1, budget=25)
        assert result.nfev == 25 and "budget" in result.message
        with Archive(tmp_path / "archive.sqlite") as archive:
            assert len(archive) == 25
        feasible = [r for r in result.history if r.feasible]
        assert feasible and result.fun == min(r.objective for r in feasible)
        height = result.x[list(problem.variables).index("height")]
        tread = result.x[list(problem.variables).index("tread")]
        assert height >= 0.37 - 1e-9 and tread * height <= 1.0 + 1e-9
    finally:
        unregister_method("random")
    with pytest.raises(ValueError, match="optimizer.method must be one of"):
        problem_from_dict({"name": "toy", "model": "analytic", "formulation": "n_min",
                           "variables": {"names": ["tread", "height"]}, "optimizer": {"method": "random"}})
    with pytest.raises(ValueError, match="built-in"):
        unregister_method("sqp")


# --------------------------------------------------------------------------- a material law of one's own
def bilinear_strain(material, stress):
    """The toy law's ε(|σ|) [-]: σ/E to Fty, then Fty/E + (σ − Fty)/H (|σ| [Pa])."""
    e, fty, h = material.youngs_modulus, material.yield_stress, material.law_parameter("hardening_modulus")
    return np.where(stress <= fty, stress / e, fty / e + (stress - fty) / h)


def bilinear_stress(material, strain):
    """The toy law's σ(|ε|) [Pa]: elastic–linear hardening, E ε to ε_y = Fty/E, then Fty + H (ε − ε_y)."""
    e, fty, h = material.youngs_modulus, material.yield_stress, material.law_parameter("hardening_modulus")
    return np.where(strain <= fty / e, e * strain, fty + h * (strain - fty / e))


def bilinear_material(name, *, youngs_modulus, yield_stress, hardening_modulus, failure_strain,
                      poisson_ratio=0.33, density=2810.0, basis="", source=""):
    """A material of the toy law [SI]: Ftu is the stress at the failure strain, n the one-point
    Ramberg–Osgood estimate through it (reported, not used)."""
    from mjgear.structure.materials import Material, ramberg_osgood_exponent

    ultimate = yield_stress + hardening_modulus * (failure_strain - yield_stress / youngs_modulus)
    n = ramberg_osgood_exponent(youngs_modulus=youngs_modulus, yield_stress=yield_stress,
                                ultimate_stress=ultimate, ultimate_strain=failure_strain)
    return Material(name, youngs_modulus, poisson_ratio, density, yield_stress, ultimate, min(n, 1000.0),
                    failure_strain, basis, source, law="bilinear", law_parameters={"hardening_modulus": hardening_modulus})


def read_bilinear(entry):
    """The toy law's table in a deck or the library: E, Fty, H (stresses), ε_f, ν, ρ."""
    return bilinear_material(entry.name, youngs_modulus=entry.stress("youngs_modulus"),
                             yield_stress=entry.stress("yield_stress"),
                             hardening_modulus=entry.stress("hardening_modulus"),
                             failure_strain=entry.value("failure_strain"), poisson_ratio=entry.value("poisson_ratio"),
                             density=entry.value("density"), basis=entry.text("basis", ""),
                             source=entry.text("source", entry.default_source))


def check_bilinear(material):
    """The toy law's own check: 0 < H < E."""
    if not 0.0 < material.law_parameter("hardening_modulus") < material.youngs_modulus:
        raise ValueError("hardening_modulus must lie in (0, youngs_modulus).")


@pytest.fixture
def bilinear_law():
    from mjgear.structure.materials import MaterialLaw, register_material_law, unregister_material_law

    law = MaterialLaw("bilinear", bilinear_strain, bilinear_stress, read_bilinear,
                      keys=("youngs_modulus", "yield_stress", "hardening_modulus", "failure_strain", "poisson_ratio",
                            "density", "basis", "source"),
                      parameters=("hardening_modulus",), check=check_bilinear, description="elastic–linear hardening")
    register_material_law(law)
    try:
        yield law
    finally:
        unregister_material_law("bilinear")


def bilinear_moment(section, material, curvature):
    """Closed form of the toy law's M(κ) = ∫ σ(κ y) y dA over the annulus [N·m], once the
    elastic band |y| < c = ε_y/κ lies inside the bore's radius (κ ≥ ε_y/r_i).

    σ(ε) = H ε + (E − H) clip(ε, ±ε_y), so M = H κ I + (E − H) [ε_y Z − ∫_{|y|<c} (ε_y |y| − κ y²) dA]
    with Z = ∫|y| dA = (D³ − d³)/6 (the fully plastic section modulus) and the band's wall, of
    width 2 (√(R² − y²) − √(r² − y²)), integrated in closed form.
    """
    big_r, r = section.outer_radius, section.inner_radius
    e, fty, h = material.youngs_modulus, material.yield_stress, material.law_parameter("hardening_modulus")
    yield_strain = fty / e
    c = yield_strain / curvature
    assert c <= r

    def first(radius):  # ∫_0^c y √(R² − y²) dy
        return (radius**3 - (radius**2 - c**2) ** 1.5) / 3.0

    def second(radius):  # ∫_0^c y² √(R² − y²) dy
        return (c * (2.0 * c**2 - radius**2) * np.sqrt(radius**2 - c**2) + radius**4 * np.arcsin(c / radius)) / 8.0

    plastic_modulus = 4.0 / 3.0 * (big_r**3 - r**3)
    band = 4.0 * (yield_strain * (first(big_r) - first(r)) - curvature * (second(big_r) - second(r)))
    return h * curvature * section.second_moment + (e - h) * (yield_strain * plastic_modulus - band)


def test_a_registered_material_law_is_a_material_with_its_curve_and_moment(bilinear_law):
    """The toy law, entered once in the table: a material of it follows its closed form both
    ways (odd, to round-off), its dict names the law and reads back, it pickles with its law,
    and the fibre-integrated moment of a thin tube at the failure curvature is the closed form
    of the law's (nearly) fully plastic section."""
    import pickle

    from mjgear.structure.materials import (Material, MaterialEntry, law_names, material_table, read_material,
                                            unregister_material_law)
    from mjgear.structure.section import TubeSection, moment_curvature

    assert law_names() == ("ramberg_osgood", "tabulated", "bilinear")
    m = bilinear_material("toy", youngs_modulus=71.0e9, yield_stress=500.0e6, hardening_modulus=1.0e9,
                          failure_strain=0.10)
    strain = np.linspace(-0.12, 0.12, 2401)
    closed = np.where(np.abs(strain) <= 500e6 / 71e9, 71e9 * strain,
                      np.sign(strain) * (500e6 + 1.0e9 * (np.abs(strain) - 500e6 / 71e9)))
    np.testing.assert_allclose(m.stress(strain), closed, rtol=1e-15, atol=1e-6)
    np.testing.assert_allclose(m.strain(m.stress(strain)), strain, rtol=1e-12, atol=1e-18)
    assert m.ultimate_stress == pytest.approx(500e6 + 1.0e9 * (0.10 - 500e6 / 71e9), rel=1e-15)
    assert m.yield_strain == pytest.approx(500e6 / 71e9, rel=1e-15)
    data = m.to_dict()
    assert data["law"] == "bilinear" and data["law_parameters"] == {"hardening_modulus": 1.0e9}
    assert Material.from_dict(data) == m
    with pytest.raises(ValueError, match=r"hardening_modulus must lie in \(0, youngs_modulus\)"):
        Material.from_dict({**data, "law_parameters": {"hardening_modulus": 80.0e9}})  # the law's own check
    with pytest.raises(ValueError, match=r"material law 'bilinear' takes the parameters \(hardening_modulus\); got \(\)"):
        Material.from_dict({k: v for k, v in data.items() if k != "law_parameters"})

    section = TubeSection(0.0762, 0.0730)  # 76.2 × 1.6 mm
    curve = moment_curvature(section, m, "fiber")
    kappa = curve.failure_curvature
    # Tolerance 2e-5: the ring function integrates σ(e sin φ) with 96 Gauss–Legendre points in
    # φ across the kink at sin φ = ε_y/e (the derivative jumps there, so the rule converges
    # algebraically, not spectrally: 4e-6 here); the 4097-point spline in e and the 24-point
    # rule across the wall add far less.
    assert curve.ultimate_moment == pytest.approx(bilinear_moment(section, m, kappa), rel=2e-5)
    assert float(curve.moment_at(0.5 * kappa)) == pytest.approx(bilinear_moment(section, m, 0.5 * kappa), rel=2e-5)
    # the closed form itself: at large curvature the wall is fully plastic, (1 − H/E) Fty (D³ − d³)/6
    # plus the hardening's H κ I, less the elastic band's ≈ (ε_y/ε_f)²/6 of the plastic moment
    fully_plastic = (1.0 - 1.0e9 / 71e9) * 500e6 * (0.0762**3 - 0.0730**3) / 6.0 + 1.0e9 * kappa * section.second_moment
    deficit = 1.0 - bilinear_moment(section, m, kappa) / fully_plastic
    assert 0.0 < deficit < (500e6 / 71e9 / 0.10) ** 2 / 6.0 * 1.1

    table = material_table(m)  # what a deck written from code gives it (SI), read back by the law
    assert table == {"youngs_modulus": 71.0e9, "yield_stress": 500.0e6, "hardening_modulus": 1.0e9, "failure_strain": 0.10,
                     "poisson_ratio": 0.33, "density": 2810.0, "basis": "", "source": "", "law": "bilinear"}
    assert read_material(MaterialEntry("toy", table, where="materials.toy")) == m

    pickled = pickle.dumps(m)  # the law travels with the material (to a process that lacks it)
    unregister_material_law("bilinear")
    again = pickle.loads(pickled)  # entered again by the unpickling
    assert again == m and "bilinear" in law_names()
    assert again.stress(0.05) == m.stress(0.05)


def test_a_deck_and_the_library_read_a_registered_law_by_its_name(bilinear_law, tmp_path):
    """``law = "bilinear"`` in a deck's [materials] (stresses in its MPa) and in a library file
    (SI) reads the toy law's keys; an unknown law is an error naming the known ones; a key of
    the toy law without its name is refused by the default law."""
    from mjgear.gear.deck import gear_from_dict
    from mjgear.io import read_toml, resource_path
    from mjgear.structure.library import load_material_library

    data = read_toml(resource_path("data", "decks", "straight-leg-2700kg.toml"))
    toy = {"law": "bilinear", "youngs_modulus": 71000.0, "yield_stress": 435.0, "hardening_modulus": 700.0,
           "failure_strain": 0.10, "poisson_ratio": 0.33, "density": 2810.0}
    data["materials"]["Al7075-T73"] = toy
    deck = gear_from_dict(data, source="toy deck")
    m = deck.fwd.material
    assert m.law == "bilinear" and m.law_parameter("hardening_modulus") == 700.0e6
    assert m.yield_stress == 435.0e6 and m.source == "toy deck"
    assert float(m.stress(0.05)) == pytest.approx(435e6 + 700e6 * (0.05 - 435e6 / 71e9), rel=1e-15)

    data["materials"]["Al7075-T73"] = {**toy, "law": "trilinear"}
    with pytest.raises(ValueError, match=r"toy deck: materials\.Al7075-T73: unknown material law 'trilinear'; "
                                         r"known laws: ramberg_osgood, tabulated, bilinear\."):
        gear_from_dict(data, source="toy deck")
    data["materials"]["Al7075-T73"] = {k: v for k, v in toy.items() if k != "law"} | {"ultimate_stress": 505.0}
    with pytest.raises(ValueError, match=r"the 'ramberg_osgood' law takes no hardening_modulus"):
        gear_from_dict(data, source="toy deck")

    library = tmp_path / "materials.toml"
    library.write_text('["toy"]\nlaw = "bilinear"\nyoungs_modulus = 71.0e9\nyield_stress = 435.0e6\n'
                       'hardening_modulus = 0.7e9\nfailure_strain = 0.10\npoisson_ratio = 0.33\ndensity = 2810.0\n',
                       encoding="utf-8")
    toy_library = load_material_library(library)["toy"]
    assert toy_library.law == "bilinear" and toy_library.law_parameter("hardening_modulus") == 0.7e9
    assert float(toy_library.stress(0.05)) == float(m.stress(0.05))
    unknown = tmp_path / "unknown.toml"
    unknown.write_text(library.read_text(encoding="utf-8").replace('"bilinear"', '"trilinear"'), encoding="utf-8")
    with pytest.raises(ValueError, match=r"unknown material law 'trilinear'; known laws: ramberg_osgood, tabulated, bilinear"):
        load_material_library(unknown)


# --------------------------------------------------------------------------- a landing condition of one's own
def hard_landing_cases(settings, mass, cg_x, weight):
    """The toy condition: the level limit drop at 1.2 × the limit sink speed (a 44 % harder
    landing), same lift and friction."""
    from mjgear.certify.certification import CaseSpec, _mass_key, _sink_speed
    from mjgear.simulation.cases import DropCase

    v = 1.2 * _sink_speed(settings.limit_drop_height)
    case = DropCase(sink_speed=v, lift_ratio=settings.limit_lift_ratio, friction=settings.friction)
    return [CaseSpec(key=f"hard-{_mass_key(mass, cg_x)}", title="hard landing, level", rule="toy 1.1", mass=mass,
                     cg_x=cg_x, weight=weight, case=case, how=f"level drop at {v:.3f} m/s (1.2 × the limit drop's)")]


def hard_landing_checks(spec, metrics, settings):
    """The toy condition's own limit: load factor ≤ 6."""
    from mjgear.certify.certification import Check

    return [Check("load_factor", metrics.load_factor, "<=", 6.0, "-", "toy 1.1: hard landing load factor")]


HARD_LANDING_PARAGRAPH = "Toy 1.1 Hard landing: the level limit drop at 1.2 times its sink speed; load factor at most 6."


@pytest.mark.slow
def test_a_registered_landing_condition_runs_in_certify_and_its_report(tmp_path):
    """The toy condition, entered once, is planned, dropped after the built-in cases, judged
    on the common limits and its own, and quoted in the report. Physics: 1.44 × the kinetic
    energy on the same gear raises the load factor above the level limit drop's (the gear's
    force grows with its stroke) but by less than 1.2² (it yields on the plateau)."""
    from mjgear.certify.certification import (CertificationSettings, LandingCondition, all_rules, certify,
                                              planned_drops, register_landing_condition, rule_paragraph,
                                              unregister_landing_condition)
    from mjgear.present.certification_report import write_certification

    settings = CertificationSettings(weights=(2700.0, 2700.0), attitudes=())
    plain = planned_drops(settings)
    register_landing_condition(LandingCondition("toy 1.1", HARD_LANDING_PARAGRAPH, hard_landing_cases,
                                                hard_landing_checks, planned_drops=1))
    try:
        assert planned_drops(settings) == plain + 1
        assert rule_paragraph("toy 1.1") == HARD_LANDING_PARAGRAPH
        ticks = []
        certification = certify(mjgear.GearDesign(), settings, progress=lambda title, done, total: ticks.append(
            (title, done, total)), keep_results=False)
        written = write_certification(certification, tmp_path, plots=False)
    finally:
        unregister_landing_condition("toy 1.1")
    assert "toy 1.1" not in all_rules() and planned_drops(settings) == plain
    hard = [o for o in certification.outcomes if o.spec.rule == "toy 1.1"]
    level = next(o for o in certification.outcomes if o.spec.title == "limit drop, level")
    assert len(hard) == 1 and certification.outcomes[-1] is hard[0]
    assert [c.name for c in hard[0].checks] == ["failure_strain_ratio", "clearance", "load_factor"]
    assert hard[0].checks[-1].source == "toy 1.1: hard landing load factor"
    n_hard, n_level = hard[0].metrics.load_factor, level.metrics.load_factor
    assert n_level < n_hard < 1.44 * n_level
    assert any(title == "hard landing, level, 2700 kg" and total == plain + 1 for title, _, total in ticks)
    data = certification.to_dict()
    assert data["rules"]["toy 1.1"] == HARD_LANDING_PARAGRAPH
    assert next(c for c in data["cases"] if c["rule"] == "toy 1.1")["paragraph"] == HARD_LANDING_PARAGRAPH
    report = next(p for p in written if p.suffix == ".md").read_text(encoding="utf-8")
    assert f"- **toy 1.1**: {HARD_LANDING_PARAGRAPH}" in report


def test_a_landing_condition_is_checked():
    from mjgear.certify.certification import (CertificationSettings, LandingCondition, _registered_cases,
                                              register_landing_condition, unregister_landing_condition)

    with pytest.raises(ValueError, match="built in"):
        LandingCondition("27.725", "again", hard_landing_cases)
    with pytest.raises(TypeError, match="callables"):
        LandingCondition("toy 1.1", "text", "not a function")
    with pytest.raises(ValueError, match="planned_drops"):
        LandingCondition("toy 1.1", "text", hard_landing_cases, planned_drops=-1)
    with pytest.raises(TypeError, match="LandingCondition"):
        register_landing_condition("toy 1.1")
    unregister_landing_condition("toy 1.1")  # none registered: a no-op
    register_landing_condition(LandingCondition("toy 1.2", "mislabelled", hard_landing_cases))
    try:
        register_landing_condition(LandingCondition("toy 1.2", "mislabelled", hard_landing_cases))  # the same: a no-op
        with pytest.raises(ValueError, match="registered already"):
            register_landing_condition(LandingCondition("toy 1.2", "again", hard_landing_cases))
        with pytest.raises(ValueError, match="CaseSpecs of rule 'toy 1.2'"):  # its cases name toy 1.1
            _registered_cases(CertificationSettings(weights=(2700.0, 2700.0)), 2700.0, 0.0, "minimum and maximum")
    finally:
        unregister_landing_condition("toy 1.2")
