"""Shared fixtures: repository paths, the study configs and the tiny study (one digital-twin participant)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest
import yaml

from emgsim.errors import InputError
from emgsim.synth import twin

REPO = Path(__file__).resolve().parents[1]


@contextmanager
def raises_input_error(*fragments: str) -> Iterator[pytest.ExceptionInfo[InputError]]:
    """Expect an InputError whose message contains every fragment."""
    with pytest.raises(InputError) as info:
        yield info
    message = str(info.value)
    for fragment in fragments:
        assert fragment in message, f"{fragment!r} not in {message!r}"


@pytest.fixture(scope="session")
def repo() -> Path:
    return REPO


@pytest.fixture(scope="session")
def study_config() -> dict:
    return yaml.safe_load((REPO / "config" / "config.yaml").read_text())


@pytest.fixture(scope="session")
def synth_config() -> dict:
    return yaml.safe_load((REPO / "config" / "synth.yaml").read_text())


@pytest.fixture(scope="session")
def cohort_results(study_config) -> dict:
    """The committed cohort (data/raw) read and preprocessed in memory, once per session
    (``emgsim.synth.validation.preprocess_cohort``: participant -> (recordings, preprocessing))."""
    from emgsim.synth.validation import preprocess_cohort

    return preprocess_cohort(study_config, root=REPO)


@pytest.fixture(scope="session")
def tiny_raw(tmp_path_factory) -> Path:
    """A one-participant, one-trial digital-twin recording (``emgsim.synth.twin``, the generator of the
    committed cohort: the angle is what the model makes of the hidden excitations), generated once per session
    into ``<root>/data/raw`` with its sheet; 4 cycles, so 2 calibrate and 2 are held out (make_tiny_study)."""
    root = tmp_path_factory.mktemp("tiny_raw")
    cfg = twin.load_config(REPO / "config" / "twin.yaml")
    cfg["participants"] = [{"id": "T01", "sex": "F", "age_years": 22, "n_trials": 1, "format": "csv"}]
    cfg["cycles_per_trial"] = [4, 4]
    cfg["model"] = str(REPO / cfg["model"])
    raw = root / "data" / "raw"
    raw.mkdir(parents=True)
    twin.write_cohort(cfg, raw, repo_root=root)
    return root


def make_tiny_study(repo: Path, tiny_raw: Path, where: Path) -> Path:
    """A working directory with the tiny study (``tiny_raw``'s recording) and its config: the shipped config
    with 2 calibration cycles (of the trial's 4)."""
    shutil.copytree(tiny_raw / "data", where / "data")
    (where / "config").mkdir(parents=True)
    shutil.copy(where / "data" / "raw" / "participants.tsv", where / "config" / "participants.tsv")
    config = yaml.safe_load((repo / "config" / "config.yaml").read_text())
    config["excitation_mapping"]["calibration_cycles"]["n_cycles"] = 2
    for key in ("scenarios", "model"):  # config files other than the sheet: copies, so a test may edit them
        shutil.copy(repo / config[key], where / config[key])
    (where / "config" / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))
    return where


def run_snakemake(
    repo: Path, workdir: Path, *args: str, timeout_s: float = 900
) -> subprocess.CompletedProcess:
    exe = Path(sys.executable).with_name("snakemake")
    # The rule scripts must import this checkout's package (not another editable install), whatever the
    # caller's PYTHONPATH says; a relative PYTHONPATH would break under --directory.
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join([str(repo / "src"), *filter(None, [env.get("PYTHONPATH")])])
    return subprocess.run(
        [str(exe), "-s", str(repo / "Snakefile"), "--directory", str(workdir), "--cores", "2", *args],
        capture_output=True,
        text=True,
        timeout=timeout_s,
        env=env,
    )


@pytest.fixture(scope="session")
def tiny_study(repo, tiny_raw, tmp_path_factory) -> Path:
    """The tiny study run once through the whole workflow, shared by the end-to-end tests (read-only:
    a test that modifies files works on a copy)."""
    workdir = make_tiny_study(repo, tiny_raw, tmp_path_factory.mktemp("tiny"))
    with pytest.MonkeyPatch.context() as mp:
        mp.setenv("PYTHONHASHSEED", "1")
        proc = run_snakemake(repo, workdir)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return workdir
