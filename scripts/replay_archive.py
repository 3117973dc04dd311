"""Re-run archived evaluations with the code as it is now and say whether each one's metrics
are the same, bit for bit (a refactoring that changes nothing must give "identical" on all).

Run from the repository root::

    .venv/bin/python scripts/replay_archive.py out/optimize/*/archive.sqlite --last 3

Each archive's last ``--last`` finished evaluations (by their order in the archive) are run
again with :func:`mjgear.optimize.evaluation.run_evaluation` and their metrics compared with
the archived ones after the same JSON round trip. Exit status 1 if any differs.
"""

from __future__ import annotations

import argparse
import json
import sqlite3
import sys
from pathlib import Path


def replay(path: Path, last: int) -> tuple[int, int]:
    """(identical, different) of the archive's last ``last`` finished evaluations."""
    from mjgear.optimize.evaluation import run_evaluation

    with sqlite3.connect(f"file:{path}?mode=ro", uri=True) as db:
        rows = db.execute("SELECT model, design, drop_case, settings, metrics FROM evaluations WHERE status = 'ok' "
                          "ORDER BY sequence DESC LIMIT ?", (last,)).fetchall()
    same = different = 0
    for model, design, case, settings, metrics in rows:
        output = run_evaluation(model, json.loads(design), json.loads(case), json.loads(settings))
        old, new = json.loads(metrics), json.loads(json.dumps(output["metrics"]))
        if old == new:
            same += 1
            print(f"{path}: identical (load factor {old['load_factor']:.6f})")
        else:
            different += 1
            keys = [k for k in old if old.get(k) != (new or {}).get(k)]
            print(f"{path}: DIFFERENT in {', '.join(keys[:8])}{' …' if len(keys) > 8 else ''}")
    return same, different


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("archives", nargs="+", type=Path)
    parser.add_argument("--last", type=int, default=3, help="evaluations per archive (default 3)")
    args = parser.parse_args()
    totals = [0, 0]
    for path in args.archives:
        same, different = replay(path, args.last)
        totals[0] += same
        totals[1] += different
    print(f"{totals[0]} identical, {totals[1]} different")
    sys.exit(1 if totals[1] else 0)


if __name__ == "__main__":
    main()
