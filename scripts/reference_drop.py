"""Regenerate data/reference/prototype-2700kg-drop.json: the regression values of the reference drop.

Run: ``.venv/bin/python scripts/reference_drop.py`` after a deliberate change of the
model; the test ``tests/test_drop.py::test_reference_drop_regression`` compares every
later run with this file.
"""

from __future__ import annotations

from _provenance import environment

import mjgear
from mjgear.io import resource_path, write_json


def main() -> None:
    design = mjgear.GearDesign.reference()
    case = mjgear.DropCase()
    result = mjgear.drop(design, case)
    path = resource_path("data", "reference") / "prototype-2700kg-drop.json"
    write_json(path, {
        "provenance": {
            "what": "metrics of mjgear.drop(GearDesign.reference(), DropCase()) — 2 m/s, L = 2/3, friction 0.35, level",
            "produced_by": "scripts/reference_drop.py",
            **environment(),
            "tolerance": "tests compare with rel 0.1 % (load factor, strains, efficiency) and 0.1 mm (deflections, "
                         "clearance, residuals, delta deflection): the drop is smooth in its inputs (a 1e-9 change "
                         "of the design moves it by ~1e-9, issue #12), so only a change of the model or of MuJoCo's "
                         "algorithms may move it; round-off of another platform stays far below",
        },
        "case": case.to_dict(),
        "metrics": result.metrics.to_dict(),
    })
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
