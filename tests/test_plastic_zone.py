"""The plastic zone inside an element (mjgear.structure.plastic_zone): exact integrals, the stencil, the kernel."""

from __future__ import annotations

import numpy as np
import pytest

from mjgear.structure.hinge import HingeLaw, moment_gradient
from mjgear.structure.plastic_zone import gradient_nodes, gradient_stencil, section_plastic_curvature
from mjgear.structure.section import TubeSection, moment_curvature

LENGTH = 0.12  # the default element [m]


@pytest.fixture(scope="module")
def tube_curve(al7075):
    return moment_curvature(TubeSection(0.0762, 0.0635), al7075, "fiber")


def _law(mid, lower, upper, *, pairs=None, scale=None, n=1):
    ends = [((lower.moment, lower.curvature), (upper.moment, upper.curvature))] * n
    return HingeLaw.from_curves([mid] * n, [LENGTH] * n, end_curves=ends,
                                gradient_pairs=np.full((n, 2), -1) if pairs is None else pairs,
                                gradient_scale=np.zeros(n) if scale is None else scale)


def _load_at_fixed_gradient(law, r, peak_rotation, steps=400):
    """Monotonic loading of one hinge to ``peak_rotation`` with its element's gradient held at r:
    the state after it and its moment."""
    state = law.initial_state()
    for theta in np.linspace(0.0, peak_rotation, steps):
        state.moment_gradient[:] = r
        moment = law.update(np.array([[theta], [0.0]]), state)
    return state, float(np.hypot(*moment[:, 0]))


def _brute_force(sections_along, moment, r, n=4001):
    """∫ κ_p(M (1 + r x); section(x)) ds over the element, the section's own fibre backbone at
    each of ``n`` points (x from −1 to 1)."""
    x = np.linspace(-1.0, 1.0, n)
    plastic = np.array([np.interp(moment * (1.0 + r * xi), *sections_along(xi)) for xi in x])
    return 0.5 * LENGTH * np.trapezoid(plastic, x)


@pytest.mark.parametrize("r", [-0.3, -0.05, -0.012, 0.0, 0.02, 0.2])
def test_a_uniform_tube_under_a_linear_moment_is_integrated_exactly(tube_curve, r):
    """On a uniform section the three pieces' exact moment integrals add up to the element's
    exact plastic rotation ∫ κ_p(M (1 + r x)) ds. Read back through the law (the rotation grid's
    401 samples and 41 gradient nodes, both linear interpolation): measured within 0.40 % on the
    7075 plateau (α and the moment), to 0.93 of the largest moment the gradient allows; the bar
    0.5 %. (The midpoint section alone reads down to 0.13 of the exact α here.)"""
    law = _law(tube_curve, tube_curve, tube_curve)
    plastic = section_plastic_curvature(tube_curve.moment, tube_curve.curvature)
    cap = tube_curve.moment[-1] / (1.0 + abs(r))
    rotations = np.arange(law.n_points) * law.rotation_step[0]
    for fraction in (0.85, 0.93):
        target = fraction * cap
        exact = _brute_force(lambda x: plastic, target, r)
        peak = target / law.bending_stiffness[0] + exact
        assert peak < rotations[-1]
        state, moment = _load_at_fixed_gradient(law, r, peak)
        assert moment == pytest.approx(target, rel=0.005), fraction
        alpha = float(state.accumulated_plastic_rotation[0])
        assert alpha == pytest.approx(exact, rel=0.005), (fraction, alpha, exact)


def test_no_gradient_on_a_uniform_tube_is_the_midpoint_law(tube_curve):
    # r = 0 on one section: every piece reads the same curve at the same moment; the table is
    # computed on every MOMENT_STRIDE-th backbone sample and read onto the rotation grid, so it
    # equals the midpoint law's to that interpolation (measured 8e-6 rad, 1e-4 of the failure
    # rotation; bar 2e-4 of it)
    law = _law(tube_curve, tube_curve, tube_curve)
    middle = int(np.flatnonzero(gradient_nodes() == 0.0)[0])
    np.testing.assert_allclose(law.gradient_table[0, middle], law.plastic_table[0], rtol=0.0,
                               atol=2e-4 * law.failure_rotation[0])


def test_a_steep_taper_is_read_on_its_local_strength(al7075):
    """Task 4's optimum tapers 66.97 → 75.66 mm over 0.43 m on a 63.5 mm bore (a 1.7–6.1 mm wall):
    over one 0.12 m element the ultimate moment grows 76 %. Each piece reads its section at the
    moment scaled by the local strength M_u(x) (quadratic through the three sections). Against
    the fibre backbone of every section along the element (brute force, 401 sections), under a
    gradient that puts the peak utilization at the thin end (r = −0.1, moment falling toward the
    thick end) and against it (r = +0.1), at 0.97 of the largest moment: measured +0.88 % and
    +0.56 % (the midpoint section alone: −98 % and −72 %); bar 2 %."""
    d_thin, d_thick, bore = 0.06697, 0.06697 + (0.07566 - 0.06697) * LENGTH / 0.4324, 0.0635
    diameter = lambda x: d_thin + (d_thick - d_thin) * 0.5 * (1.0 + x)  # noqa: E731
    cache = {}

    def curve_at(x):
        key = round(float(x), 6)
        if key not in cache:
            c = moment_curvature(TubeSection(float(diameter(x)), bore), al7075, "fiber", n_points=401)
            cache[key] = c
        return cache[key]

    lower, mid, upper = curve_at(-1.0), curve_at(0.0), curve_at(1.0)
    law = _law(mid, lower, upper)
    xs = np.linspace(-1.0, 1.0, 401)
    plastic = {round(float(x), 6): section_plastic_curvature(curve_at(x).moment, curve_at(x).curvature) for x in xs}
    for r in (-0.1, 0.1):
        target = 0.97 * min(curve_at(x).moment[-1] / (1.0 + r * x) for x in xs)
        exact = _brute_force(lambda x: plastic[round(float(x), 6)], target, r, n=401)
        peak = target / law.bending_stiffness[0] + exact
        state, moment = _load_at_fixed_gradient(law, r, peak)
        alpha = float(state.accumulated_plastic_rotation[0])
        assert alpha == pytest.approx(exact, rel=0.02), (r, alpha, exact)


def test_the_stencil_reads_a_linear_moment_exactly_and_stops_at_kinks():
    # one member, five hinges of 0.1 m from s = 0; a point load on the edge at 0.2 m
    s = np.arange(5) * 0.1 + 0.05
    lengths = np.full(5, 0.1)
    pairs, scale = gradient_stencil(["m"] * 5, s, lengths, {("m", 0.2)})
    np.testing.assert_array_equal(pairs, [[0, 1], [0, 1], [2, 3], [2, 4], [3, 4]])
    moment = np.vstack([1000.0 * (1.0 - s), np.zeros(5)])  # falling linearly: dM/ds = −1000 N
    r = moment_gradient(moment, pairs, scale)
    np.testing.assert_allclose(r, -(0.5 * lengths * 1000.0) / moment[0], rtol=1e-12)
    lone, _ = gradient_stencil(["a", "b", "b"], np.array([0.1, 0.1, 0.3]), np.array([0.2, 0.2, 0.2]), set())
    np.testing.assert_array_equal(lone, [[-1, -1], [1, 2], [1, 2]])  # a member of one hinge has no gradient


def test_the_kernel_is_the_numpy_reference_under_gradients(tube_curve):
    """Three hinges of one member, a stencil between them, a path that loads, reverses and
    turns the bending direction: the compiled update equals update_numpy (moments, every state
    array, the plastic work) to round-off."""
    pairs, scale = gradient_stencil(["m"] * 3, np.array([0.06, 0.18, 0.30]), np.full(3, LENGTH), set())
    law = _law(tube_curve, tube_curve, tube_curve, pairs=pairs, scale=scale, n=3)
    theta_f = law.failure_rotation[0]
    t = np.linspace(0.0, 1.0, 300)[:, None]
    base = np.array([1.0, 0.6, 0.25])[None, :] * 0.4 * theta_f
    path = np.stack([base * np.sin(3.0 * t), 0.3 * base * np.sin(5.0 * t) ** 2], axis=1)
    compiled, reference = law.initial_state(), law.initial_state()
    for theta in path:
        theta = np.ascontiguousarray(theta)
        m1 = law.update(theta, compiled).copy()
        m2 = law.update_numpy(theta, reference).copy()
        np.testing.assert_allclose(m1, m2, rtol=1e-12, atol=1e-9)
    for name in ("plastic_rotation", "accumulated_plastic_rotation", "equivalent_rotation", "moment_gradient",
                 "plastic_work"):
        np.testing.assert_allclose(getattr(compiled, name), getattr(reference, name), rtol=1e-12, atol=1e-15,
                                   err_msg=name)
    assert compiled.plastic_work.min() > 0.0 and np.abs(compiled.moment_gradient).max() > 0.05


def test_a_vibrating_gradient_does_not_ratchet_the_plastic_rotation(tube_curve):
    """The gradient comes from the last step's moments, which vibrate. α grows by the table's
    increment at the current gradient, so a gradient alternating between 0.02 and 0.1 loads the
    element between the two fixed-gradient paths. (Read whole, α = max(α, table(θ*, r)) climbed to
    the envelope: the alternating path gave the r = 0.1 path's α exactly, its moment 3.4 % below
    the r = 0.06 path's; found by review.)"""
    law = _law(tube_curve, tube_curve, tube_curve)
    peak = 0.4 * law.failure_rotation[0]

    def load(gradients):
        state = law.initial_state()
        for k, theta in enumerate(np.linspace(0.0, peak, 400)):
            state.moment_gradient[:] = gradients[k % len(gradients)]
            moment = law.update(np.array([[theta], [0.0]]), state)
        return float(state.accumulated_plastic_rotation[0]), float(np.hypot(*moment[:, 0]))

    (low_alpha, low_moment), (high_alpha, high_moment) = load([0.02]), load([0.1])
    alpha, moment = load([0.02, 0.1])
    assert low_alpha < alpha < high_alpha and high_moment < moment < low_moment
    assert high_alpha - alpha > 0.2 * (high_alpha - low_alpha)
    numpy_state = law.initial_state()
    for k, theta in enumerate(np.linspace(0.0, peak, 400)):
        numpy_state.moment_gradient[:] = (0.02, 0.1)[k % 2]
        law.update_numpy(np.array([[theta], [0.0]]), numpy_state)
    assert float(numpy_state.accumulated_plastic_rotation[0]) == pytest.approx(alpha, rel=1e-12)


def test_the_kernel_is_the_numpy_reference_at_the_tables_ends(tube_curve, al7075):
    """Gradients at and next to the ends of the table (r = ±1, ±0.999: the first and last
    intervals of its 41 nodes) and rotations past the failure rotation (the table's last
    column, then the excess): the compiled update equals update_numpy step by step. The
    element's ends are other sections (thinner and thicker), so the table varies along r."""
    thin = moment_curvature(TubeSection(0.0762, 0.0660), al7075, "fiber")
    thick = moment_curvature(TubeSection(0.0762, 0.0610), al7075, "fiber")
    law = _law(tube_curve, thin, thick, n=4)
    gradients = np.array([-1.0, -0.999, 0.999, 1.0])
    compiled, reference = law.initial_state(), law.initial_state()
    for theta in np.linspace(0.0, 1.3, 200)[:, None] * law.failure_rotation[None, :]:
        compiled.moment_gradient[:] = gradients
        reference.moment_gradient[:] = gradients
        bending = np.ascontiguousarray(np.vstack([theta, 0.2 * theta]))
        m1 = law.update(bending, compiled).copy()
        m2 = law.update_numpy(bending, reference).copy()
        np.testing.assert_allclose(m1, m2, rtol=1e-12, atol=1e-9)
    for name in ("plastic_rotation", "accumulated_plastic_rotation", "equivalent_rotation", "plastic_work"):
        np.testing.assert_allclose(getattr(compiled, name), getattr(reference, name), rtol=1e-12, atol=1e-15,
                                   err_msg=name)
    # the ends of the table differ: r = −1 and r = +1 load the thin and the thick end
    alpha = compiled.accumulated_plastic_rotation
    assert abs(alpha[0] - alpha[3]) > 1e-3 * alpha.max()


def test_the_law_shapes_its_gradient_stencil_and_needs_it_with_end_sections(tube_curve):
    """A midpoint law has one (−1, −1) pair per hinge and no gradient; a law with end sections
    takes its stencil's scale as one value per hinge (a column too), and is refused without it."""
    midpoint = HingeLaw.from_curves([tube_curve] * 3, [LENGTH] * 3)
    assert midpoint.gradient_pairs.shape == (3, 2) and (midpoint.gradient_pairs == -1).all()
    law = _law(tube_curve, tube_curve, tube_curve, pairs=np.array([[-1, -1], [0, 2], [1, 2]]),
               scale=np.array([[0.0], [0.5], [0.25]]), n=3)
    assert law.gradient_scale.shape == (3,) and law.gradient_scale.tolist() == [0.0, 0.5, 0.25]
    ends = [((tube_curve.moment, tube_curve.curvature),) * 2] * 3
    message = "end_curves needs one pair per curve (3) and the gradient stencil."
    for pairs, scale, given in ((None, np.zeros(3), ends), (np.full((3, 2), -1), None, ends),
                                (np.full((3, 2), -1), np.zeros(3), ends[:2])):
        with pytest.raises(ValueError, match=f"^{message.replace('(', '[(]').replace(')', '[)]')}$"):
            HingeLaw.from_curves([tube_curve] * 3, [LENGTH] * 3, end_curves=given, gradient_pairs=pairs,
                                 gradient_scale=scale)
