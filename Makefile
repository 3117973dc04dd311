# Two entry points for a fresh clone: `make run` (the main job) and `make test`.
# Both create the virtual environment .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: run test bench paper-tasks ablation venv clean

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

# the paper's four optimization tasks (≤ 15 min each on 2 cores) and the ablation
paper-tasks: $(STAMP)
	$(BIN)/python benchmarks/paper_tasks.py --fresh

ablation: $(STAMP)
	$(BIN)/python benchmarks/bench_ablation.py

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info
