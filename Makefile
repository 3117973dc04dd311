# Two entry points for a fresh clone: `make run` (the main job) and `make test`.
# Both create the virtual environment .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: run test bench bench-mesh bench-smoothness paper-tasks bench-optimizers bench-tr-levers lhs venv clean mutants hand-mutants

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(BIN)/mjgear drop -o $(OUT)/drop

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_hinge.py
	$(BIN)/python benchmarks/bench_model.py
	$(BIN)/python benchmarks/bench_drop.py

# mesh convergence of the drop's metrics (issue #25): docs/mesh-convergence.md and its figures
# (two designs x 4 drops, ~3 min on 2 cores; more designs as DESIGNS='a.toml b.toml')
DESIGNS ?=
bench-mesh: $(STAMP)
	$(BIN)/python benchmarks/bench_mesh.py $(DESIGNS)

# the drop's smoothness in every task variable (issue #25): docs/smoothness.md and .png
# (2 designs x 18 variables x 41 drops, ~10 min on 2 cores)
bench-smoothness: $(STAMP)
	$(BIN)/python benchmarks/bench_smoothness.py

# the paper's four optimization tasks (≤ 3 min each on 2 cores)
paper-tasks: $(STAMP)
	$(BIN)/python benchmarks/paper_tasks.py --fresh

# the optimizers against each other: 2 tasks x 5 seeds x 4 arms x 160 drops (~45 min on 2 cores)
bench-optimizers: $(STAMP)
	$(BIN)/python benchmarks/bench_optimizers.py

# the trust region's levers against the --budget 40 bar of task 1, one change at a time
# (18 settings x 5 seeds x 40 drops, ~20 min on 2 cores)
bench-tr-levers: $(STAMP)
	$(BIN)/python benchmarks/bench_tr_levers.py

# every design of the paper tasks' boxes simulates: 4 x 100 drops (issue #12, ~4 min)
lhs: $(STAMP)
	$(BIN)/python benchmarks/lhs_failures.py

# Mutation testing (docs/mutation-testing.md): mutmut over hinge, section, materials, metrics
# and archive with the fast tests ([tool.mutmut] in pyproject.toml). One worker: the machine
# is shared. MUTANTS narrows the run, e.g. make mutants MUTANTS='mjgear.structure.hinge*'; mutmut keeps
# its results in mutants/ and reruns only what changed (rm -rf mutants for a fresh run).
MUTANTS ?=
MUTANTS_STAMP := $(VENV)/.mutants-installed

$(MUTANTS_STAMP): $(STAMP)
	$(BIN)/python -m pip install --quiet -e ".[test,mutants]"
	touch $(MUTANTS_STAMP)

mutants: $(MUTANTS_STAMP)
	set -f; $(BIN)/mutmut run --max-children 1 $(MUTANTS); status=$$?; \
	$(BIN)/python scripts/mutants_summary.py; exit $$status

# the hand-made mutants of issue #11 and their kind (scripts/hand_mutants.py): each must be
# killed by the tests; exit status = survivors. Edits the working tree: run nothing beside it.
hand-mutants: $(STAMP)
	$(BIN)/python scripts/hand_mutants.py

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info mutants
