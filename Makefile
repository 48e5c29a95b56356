# emgsim: the two commands a user needs are `make reproduce` and `make test`.
# Both create .venv from environment.lock (pinned, hashed) if it is missing, then install emgsim itself into it
# (editable, without dependencies: they all come from the lock). The dependency ranges are in pyproject.toml.
PYTHON ?= python3.11
VENV := .venv
BIN := $(VENV)/bin
STAMP := $(VENV)/.installed
CORES ?= 2
# Python's bytecode cache stays on for every command here: a shell that sets PYTHONDONTWRITEBYTECODE (this
# project's CI shell does) makes every process compile emgsim's modules, and pytest re-rewrite every test
# module, from source each time (measured: collecting the suite 13.4-14.4 s -> 7.0-8.0 s; each job process
# compiles its 10-30 emgsim modules, 5 ms each). The caches go to the git-ignored __pycache__ folders.
unexport PYTHONDONTWRITEBYTECODE

.PHONY: reproduce test test-cluster benchmark-scaling lint lock cohort validate audit opensim-check report-check lab clean

# emgsim itself is installed after the lock; --no-build-isolation: its build backend (setuptools, in the
# [test] extra) comes from the lock too, so `make` needs no network beyond the hashed downloads.
$(STAMP): environment.lock pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --require-hashes -r environment.lock
	$(BIN)/python -m pip install --quiet --no-deps --no-build-isolation -e .
	touch $(STAMP)

## Run the whole study (preprocessing -> ... -> every table and figure in results/), then the report (from the
## same Snakemake process and DAG: --report-after-run; nothing written on a failed run).
reproduce: $(STAMP)
	$(BIN)/snakemake --cores $(CORES) --report results/report.html --report-after-run

## Recompute every hash in results/provenance.json; names each changed/missing file, exit 1 on a mismatch.
audit: $(STAMP)
	$(BIN)/emgsim audit --manifest results/provenance.json

## OpenSim round trip (after `make reproduce`): every run in results/opensim/ re-simulated in OpenSim 4.6 from
## those files alone (model.osim, controls, the states' first row), its elbow angle compared with emgsim's; lists
## each run and the worst per family, participant and mode; exit 1 above 0.5 deg RMS (~3 min on 2 cores).
## OPENSIM_CHECK_OUT=file.tsv also writes the table.
OPENSIM_CHECK_OUT ?=
opensim-check: $(STAMP)
	$(BIN)/python -m emgsim.biomech.opensim_reference roundtrip --root results/opensim --select all \
	  --max-rms-deg 0.5 $(if $(OPENSIM_CHECK_OUT),--out $(OPENSIM_CHECK_OUT))

## Render results/report.html in headless Chromium and check it is not blank (needs: apt-get install chromium).
report-check: $(STAMP)
	$(BIN)/python scripts/report_screenshot.py results/report.html --out results/report.png

## Run the test suite (unit tests, OpenSim cross-checks, end-to-end workflow on a tiny config) in
## TEST_WORKERS pytest-xdist processes, one test file each at a time (a file's module fixtures are built once);
## the workers share one run of the tiny study (tests/conftest.py). TEST_WORKERS=0: one process.
TEST_WORKERS ?= 2
test: $(STAMP)
	$(BIN)/python -m pytest --numprocesses $(TEST_WORKERS) --dist loadfile

## Real-Slurm test (root; installs Debian's slurm-wlm and munge if missing, starts a private single-node
## cluster, runs the tiny study through profiles/slurm and checks it is byte-identical to a local run).
## .ci/run calls it after `make test`.
test-cluster: $(STAMP)
	PYTHON=$(BIN)/python tests/cluster/run_slurm_test.sh

## Scaling benchmark: the whole chain on synthetic cohorts of 5, 20 and 100 participants on $(CORES) cores
## (about 70 min on 2 cores: 3 min to generate, then 3 + 10 + 55 min); writes the "Scaling" section of
## benchmarks/RESULTS.md, benchmarks/scaling.tsv and benchmarks/scaling.png.
benchmark-scaling: $(STAMP)
	$(BIN)/python benchmarks/scaling.py --cores $(CORES)

## Lint and format checks (CI runs them): snakemake --lint, snakefmt, ruff, mypy (lenient start, pyproject.toml).
lint: $(STAMP)
	scripts/lint_workflow.sh $(BIN)/snakemake
	$(BIN)/snakefmt --check Snakefile workflow/
	$(BIN)/ruff check src tests workflow benchmarks notebooks scripts
	$(BIN)/mypy

## Regenerate environment.lock from pyproject.toml: the dependencies and the extras the project installs
## (notebooks, lab, slurm, test); needs network access to PyPI. uv keeps the versions already in
## environment.lock where they still satisfy pyproject.toml (add --upgrade to move every pin to the newest).
LOCK_EXTRAS := --extra notebooks --extra lab --extra slurm --extra test
lock:
	$(PYTHON) -m pip install --quiet "uv==0.13.8" --target .uv-tool
	PYTHONPATH=.uv-tool .uv-tool/bin/uv pip compile pyproject.toml $(LOCK_EXTRAS) --python-version 3.11 \
	  --python-platform x86_64-manylinux_2_28 --generate-hashes -o environment.lock
	rm -rf .uv-tool

## Regenerate the committed synthetic cohort (the digital twin) in data/raw/ (not part of `reproduce`; ~28 min
## on 2 cores: one direct-collocation solve per cycle). The negative-control generator stays available as
## `emgsim synth --config config/synth.yaml --out DIR` (dynamically inconsistent data, used by the tests).
cohort: $(STAMP)
	rm -rf data/raw/P0[1-5]
	$(BIN)/emgsim twin --config config/twin.yaml --out data/raw
	cp data/raw/participants.tsv config/participants.tsv

## Envelope recovery of the preprocessing against the synthetic cohort's hidden drive.
validate: $(STAMP)
	$(BIN)/emgsim validate

## Open the notebooks in JupyterLab with the project's environment (after `make reproduce`).
lab: $(STAMP)
	cd notebooks && ../$(BIN)/jupyter lab

clean:
	rm -rf results .snakemake
