# make run   : set up .venv and run the main job on the built-in default scene
# make test  : set up .venv and run the fast test suite (what CI runs)
# make bench : set up .venv and run the performance benchmarks (benchmarks/README.md) with quick
#              settings, a few CPU-minutes; `make bench FULL=1` uses the settings the recorded figures use
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

export OMP_NUM_THREADS ?= 1
# test processes (pytest-xdist): one per core, at most 4; a test file stays on one process, so its
# module fixtures are built once
TEST_WORKERS ?= auto

.PHONY: run test test-slow bench clean

ifdef FULL
BENCH_PARTICLES := --repeats 5 --events 2000000
BENCH_STEADY    := --repeat 5 --model both
BENCH_EIGEN     := --main-model --repeats 7
BENCH_ANALYSIS  := --repeats 7
else
BENCH_PARTICLES := --repeats 3 --events 500000
BENCH_STEADY    := --repeat 3 --model main-job
BENCH_EIGEN     := --main-model --repeats 3
BENCH_ANALYSIS  := --repeats 3
endif

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

$(STAMP): pyproject.toml | $(BIN)/python
	$(BIN)/python -m pip install --quiet --upgrade pip
	$(BIN)/python -m pip install --quiet -e ".[test]"
	touch $(STAMP)

run: $(STAMP)
	$(BIN)/lfo run

test: $(STAMP)
	$(BIN)/lint-imports
	$(BIN)/python -m pytest -q -n $(TEST_WORKERS) --maxprocesses 4 --dist loadfile --durations 20

test-slow: $(STAMP)
	$(BIN)/python -m pytest -q -m slow

bench: $(STAMP)
	$(BIN)/python benchmarks/bench_particles.py $(BENCH_PARTICLES)
	$(BIN)/python benchmarks/bench_hydro_steady.py $(BENCH_STEADY)
	$(BIN)/python benchmarks/bench_eigen.py $(BENCH_EIGEN)
	$(BIN)/python benchmarks/analysis_speed.py $(BENCH_ANALYSIS)

clean:
	rm -rf $(VENV) build *.egg-info .pytest_cache
