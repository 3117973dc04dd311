# Two entry points for a fresh clone: `make run` (the main job) and `make test`.
# Both create the virtual environment .venv on first use.
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
OUT ?= out

.PHONY: run test bench venv clean

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

venv: $(STAMP)

run: $(STAMP)
	$(BIN)/mjgear section --outer 0.0762 --wall 0.00635 --material Al7075-T6 -o $(OUT)/section

test: $(STAMP)
	$(BIN)/python -m pytest -q

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_hinge.py
	$(BIN)/python benchmarks/bench_model.py

clean:
	rm -rf $(VENV) $(OUT) build *.egg-info
