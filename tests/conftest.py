"""Shared fixtures and the deterministic hypothesis profile."""

from __future__ import annotations

import os
import sys

# As the command line does (mjgear.cli): without a display, MuJoCo's renderer on EGL. It must be
# set before mujoco is imported, which the package itself no longer does for you.
if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY") or sys.platform == "darwin"):
    os.environ.setdefault("MUJOCO_GL", "egl")

import pytest  # noqa: E402
from hypothesis import HealthCheck, settings

from mjgear.structure.library import get_material
from mjgear.structure.materials import Material
from mjgear.structure.section import TubeSection

# Deterministic property tests (as scipy's conftest): same examples on every run.
settings.register_profile(
    "mjgear",
    derandomize=True,
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.load_profile(os.environ.get("MJGEAR_HYPOTHESIS_PROFILE", "mjgear"))


@pytest.fixture(scope="session")
def al7075() -> Material:
    """Al 7075-T6 from the shipped library."""
    return get_material("Al7075-T6")


@pytest.fixture(scope="session")
def reference_tube() -> TubeSection:
    """The paper-scale cross-member tube, 76.2 × 6.35 mm."""
    return TubeSection.from_wall(0.0762, 0.00635)


def elastic_perfectly_plastic(yield_stress: float = 500e6, youngs_modulus: float = 70e9) -> Material:
    """A tabulated elastic–perfectly-plastic material (no hardening)."""
    yield_strain = yield_stress / youngs_modulus
    return Material.from_table(
        "EPP",
        [0.0, yield_strain, 0.5],
        [0.0, yield_stress, yield_stress],
        poisson_ratio=0.3,
        density=2800.0,
    )


@pytest.fixture(scope="session")
def reference_drop():
    """The reference drop (2700 kg, 2 m/s, L = 2/3, friction 0.35), shared by the test modules."""
    import mjgear

    return mjgear.drop(mjgear.GearDesign.reference(), mjgear.DropCase(sink_speed=2.0, lift_ratio=2 / 3, friction=0.35))


@pytest.fixture(scope="session")
def reference_drop_full():
    """The reference drop on the full model (``symmetry="full"``), for the symmetry checks: with
    MuJoCo's Newton solver, whose answer does not depend on the order of the constraint rows
    (the ``auto`` choice for the full model's 239 dofs is PGS, whose Gauss–Seidel sweep does:
    there the two sides differ by 4e-6 in deflection, which the skids' stick–slip grows to
    0.7 % in the sampled ground forces)."""
    import mjgear
    from mjgear.gear.geometry import ModelSettings

    return mjgear.drop(mjgear.GearDesign.reference(), mjgear.DropCase(symmetry="full"),
                       settings=ModelSettings(solver="Newton"))


@pytest.fixture
def run_until_killed():
    """Run ``target(*args)`` in a spawned child that is meant to die by SIGKILL and return
    its exit code; a child still alive after ``timeout`` seconds is killed (never left running)."""
    import multiprocessing

    def run(target, args, timeout: float = 120.0) -> int | None:
        child = multiprocessing.get_context("spawn").Process(target=target, args=args)
        child.start()
        try:
            child.join(timeout)
        finally:
            if child.is_alive():
                child.kill()
                child.join()
        return child.exitcode

    return run
