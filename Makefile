# aris-ctl: the two set-up commands are `make demo` and `make test`.
PY      ?= python3
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed
ARIS    := $(BIN)/aris-ctl
DEMO_CONFIG ?= configs/aris.yaml
DEMO_DIR    ?= reports/aris

.PHONY: setup bytecode demo test bench lint clean

$(STAMP): pyproject.toml
	$(PY) -m venv $(VENV)
	$(BIN)/pip install --quiet --upgrade pip
	$(BIN)/pip install --quiet -e '.[dev]'
	# numba compiles the ARIS chain kernels once, here, not in a user's first simulation
	$(BIN)/python -c "from aris_ctl.models.assembly_batch import compile_kernels; compile_kernels()"
	touch $(STAMP)

setup: $(STAMP)

# the package's bytecode, as a regular install has it: the editable install has none, and where
# PYTHONDONTWRITEBYTECODE is set no command writes it, so each would compile the ~1.3 MB of
# source it imports (~0.3 s a process). Quick when up to date (mtimes only).
bytecode: $(STAMP)
	@$(BIN)/python -m compileall -q aris_ctl

demo: bytecode
	$(BIN)/python -m aris_ctl.app.demo $(DEMO_CONFIG) $(DEMO_DIR)

test: bytecode
	MPLBACKEND=Agg $(BIN)/python -m pytest -q -x --durations=10

bench: bytecode
	MPLBACKEND=Agg $(BIN)/python -m bench.run_all

lint: $(STAMP)
	$(BIN)/ruff check aris_ctl tests bench

clean:
	rm -rf $(VENV) reports/* .pytest_cache
