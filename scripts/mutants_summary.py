"""Per-module summary of the last mutmut run (``make mutants``; docs/mutation-testing.md).

Reads mutmut's results under ``mutants/`` (``<module>.py.meta``) and prints, for every
mutated module, the number of mutants, killed, timeout, survived, equivalent and not
covered ("no test": no selected test calls the function), the raw rate
(killed + timeout) / mutants and the kill rate (killed + timeout) / (mutants − equivalent),
both over the mutants checked in the last run ("unrun" are left out). Equivalent
mutants (no observable change) are listed with their reason in
``docs/mutation-equivalent.txt``; every other survivor is printed with a one-line diff
so that it can be killed. The status codes are mutmut's own (``mutmut.stats``).

Usage: ``python scripts/mutants_summary.py [--equivalent]`` from the repository root.
"""

from __future__ import annotations

import argparse
import ast
import difflib
import json
import sys
from collections import Counter
from pathlib import Path

from mutmut.stats import status_by_exit_code

ROOT = Path(__file__).resolve().parents[1]
MUTANTS = ROOT / "mutants"
EQUIVALENT = ROOT / "docs" / "mutation-equivalent.txt"


def equivalent_mutants(path: Path = EQUIVALENT) -> dict[str, str]:
    """``{mutant id: reason}`` from lines ``<id>  <reason>`` ('#' starts a comment)."""
    found: dict[str, str] = {}
    if not path.is_file():
        return found
    for line in path.read_text(encoding="utf-8").splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            name, _, reason = line.partition(" ")
            found[name] = reason.strip()
    return found


def _function_sources(mutated_file: Path) -> dict[str, str]:
    source = mutated_file.read_text(encoding="utf-8")
    lines = source.splitlines()
    return {  # by line numbers: ast.get_source_segment re-splits the file on every call
        node.name: "\n".join(lines[node.lineno - 1 : node.end_lineno])
        for node in ast.walk(ast.parse(source))
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef))
    }


def one_line_diff(functions: dict[str, str], mutant: str) -> str:
    """The changed lines of a mutant against its original function, on one line."""
    local = mutant.rsplit(".", 1)[-1]
    original = functions.get(local.rsplit("__mutmut_", 1)[0] + "__mutmut_orig", "")
    mutated = functions.get(local, "")
    changed = [
        line[0] + " " + line[1:].strip()
        for line in difflib.unified_diff(original.splitlines()[1:], mutated.splitlines()[1:], lineterm="", n=0)
        if line[:1] in "-+" and not line.startswith(("---", "+++"))
    ]
    return "  ".join(changed) if changed else "(no textual change)"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--equivalent", action="store_true", help="also list the equivalent mutants")
    args = parser.parse_args(argv)
    metas = sorted(MUTANTS.rglob("*.py.meta"))
    if not metas:
        print("no mutmut results under mutants/: run `make mutants` first", file=sys.stderr)
        return 1
    equivalent = equivalent_mutants()
    header = (f"{'module':<22}{'mutants':>8}{'killed':>8}{'timeout':>8}{'survived':>9}{'equiv.':>7}"
              f"{'no test':>8}{'unrun':>6}{'raw':>8}{'kill rate':>10}")
    print(header)
    print("-" * len(header))
    survivors: list[tuple[str, str, str]] = []
    all_survived: set[str] = set()
    for meta in metas:
        codes = json.loads(meta.read_text(encoding="utf-8"))["exit_code_by_key"]
        module = str(meta.relative_to(MUTANTS))[: -len(".py.meta")].replace("/", ".")
        status = {name: status_by_exit_code[code] for name, code in codes.items()}
        counts = Counter(status.values())
        survived = [name for name, s in status.items() if s == "survived"]
        all_survived.update(survived)
        n_equivalent = sum(name in equivalent for name in survived)
        detected = counts["killed"] + counts["timeout"]
        checked = len(status) - counts["not checked"]
        rate = detected / (checked - n_equivalent) if checked > n_equivalent else float("nan")
        raw = detected / checked if checked else float("nan")
        print(f"{module:<22}{len(status):>8}{counts['killed']:>8}{counts['timeout']:>8}{len(survived):>9}"
              f"{n_equivalent:>7}{counts['no tests']:>8}{counts['not checked']:>6}{raw:>8.1%}{rate:>10.1%}")
        other = {s for s in counts if s not in ("killed", "timeout", "survived", "no tests", "not checked")}
        for s in sorted(other):
            print(f"    {counts[s]} {s}")
        functions = _function_sources(meta.with_suffix(""))
        for name in sorted(survived, key=lambda n: (n.rsplit("__mutmut_", 1)[0], int(n.rsplit("_", 1)[1]))):
            if name not in equivalent or args.equivalent:
                tag = "equivalent" if name in equivalent else "survived"
                survivors.append((tag, name, one_line_diff(functions, name)))
        survivors += [("no tests", n, one_line_diff(functions, n)) for n, s in status.items() if s == "no tests"]
    stale = sorted(set(equivalent) - all_survived)
    if survivors:
        print("\nsurviving mutants (not listed as equivalent in docs/mutation-equivalent.txt):"
              if not args.equivalent else "\nsurviving mutants:")
        for tag, name, diff in survivors:
            print(f"  [{tag}] {name}\n      {diff}")
    if stale:
        print("\nlisted as equivalent but not surviving in this run (killed, renumbered or not run):")
        for name in stale:
            print(f"  {name}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
