"""Record the converged reference drops: the model run at half its time step.

Run: ``.venv/bin/python scripts/reference_converged.py`` (about a minute). Writes
``data/reference/converged-drops.json``: the metrics of the reference design dropped at
2 m/s, L = 2/3, friction 0.35 — level at 2025, 2700 and 3375 kg, and at 2700 kg with
pitch 5° and with roll 5° — each at β/2, half the default step (β, the stiffness-
proportional damping coefficient), with the current numerics.

``data/reference/converged-drops-before-12.json`` holds the same cases produced by this
script with the model of mjgear before issue #12 (full model, elliptic cone, MuJoCo's
contact friction, dynamic unloading; commit 77642f6). Both are yardsticks of
``tests/test_drop_accuracy.py``: the default against its own β/2, and the new numerics
with MuJoCo's friction against the model before them.
"""

from __future__ import annotations

import dataclasses
import math
import sys

from _provenance import environment

import mjgear
from mjgear.io import resource_path, write_json
from mjgear.model.mjcf import gear_model

CASES = {
    "level-2025kg": {"mass": 2025.0},
    "level-2700kg": {"mass": 2700.0},
    "level-3375kg": {"mass": 3375.0},
    "pitch5-2700kg": {"mass": 2700.0, "pitch": math.radians(5.0)},
    "roll5-2700kg": {"mass": 2700.0, "roll": math.radians(5.0)},
}


def main() -> None:
    out = {}
    reference = mjgear.GearDesign.reference()
    for name, spec in CASES.items():
        design = dataclasses.replace(reference, mass=spec["mass"])
        beta_step = gear_model(design).damping_coefficient  # β (the default step is 1.5 β)
        case = mjgear.DropCase(pitch=spec.get("pitch", 0.0), roll=spec.get("roll", 0.0), timestep=0.5 * beta_step)
        result = mjgear.drop(design, case)
        out[name] = {"mass": spec["mass"], "case": case.to_dict(), "metrics": result.metrics.to_dict(),
                     "n_steps": result.history.n_steps, "wall_time": result.history.wall_time}
        print(f"{name}: n = {result.metrics.load_factor:.4f}, {result.history.n_steps} steps, "
              f"{result.history.wall_time:.1f} s", file=sys.stderr)
    path = resource_path("data", "reference") / "converged-drops.json"
    write_json(path, {
        "provenance": {
            "what": "converged reference drops: the reference design (mass varied), 2 m/s, L = 2/3, friction 0.35, "
                    "at half the default step (beta/2)",
            "model": "the default numerics of this commit (half model where symmetric, bristle friction, "
                     "static unloading)",
            "produced_by": "scripts/reference_converged.py",
            **environment(),
            "tolerance": "the default numerics must stay within 1 % on load factor and deflections and 2 % on "
                         "max strain (issue #12)",
        },
        "cases": out,
    })
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
