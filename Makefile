# emgsim: the two commands a user needs are `make reproduce` and `make test`.
# Both create .venv from environment.lock (pinned, hashed) if it is missing.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= 2

.PHONY: reproduce test test-cluster benchmark-scaling lint lock cohort audit benchmark clean

$(STAMP): environment.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --require-hashes -r environment.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

## Run the whole study: preprocessing -> ... -> every table and figure (results/).
reproduce: $(STAMP)
	$(BIN)/snakemake --cores $(CORES)

## Run the test suite (unit tests, OpenSim cross-checks, end-to-end workflow on a tiny config).
test: $(STAMP)
	$(BIN)/python -m pytest

## Real-Slurm test (root; installs Debian's slurm-wlm and munge if missing, starts a private single-node
## cluster, runs the tiny study through profiles/slurm and checks it is byte-identical to a local run).
test-cluster: $(STAMP)
	PYTHON=$(BIN)/python tests/cluster/run_slurm_test.sh

## Scaling benchmark: synthetic cohorts of 5, 20 and 100 participants on $(CORES) cores (~15 min);
## writes the "Scaling" section of benchmarks/RESULTS.md and benchmarks/scaling.png.
benchmark-scaling: $(STAMP)
	$(BIN)/python benchmarks/scaling.py --cores $(CORES)

lint: $(STAMP)
	$(BIN)/snakemake --lint
	$(BIN)/ruff check src tests workflow benchmarks

## Regenerate environment.lock from requirements.in (needs network access to PyPI).
lock:
	$(PYTHON) -m pip install --quiet "uv==0.13.8" --target .uv-tool
	PYTHONPATH=.uv-tool .uv-tool/bin/uv pip compile requirements.in --python-version 3.11 \
	  --python-platform x86_64-manylinux_2_28 --generate-hashes -o environment.lock
	rm -rf .uv-tool

## Regenerate the committed synthetic cohort in data/raw/ (not part of `reproduce`).
cohort: $(STAMP)
	$(BIN)/emgsim synth --config config/synth.yaml --out data/raw

clean:
	rm -rf results .snakemake
