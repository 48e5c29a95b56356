"""End-to-end: the Snakemake workflow on a tiny config (one synthetic participant, one short trial)."""

from __future__ import annotations

import json

import pandas as pd
import pytest
from conftest import make_tiny_study, run_snakemake

pytestmark = pytest.mark.workflow


@pytest.fixture(scope="module")
def tiny_run(tiny_study):
    return tiny_study


def test_preprocessing_outputs(tiny_run) -> None:
    out = tiny_run / "results" / "preprocessed" / "T01"
    for name in ("activations.parquet", "cycles.tsv", "qc.png", "report.json"):
        assert (out / name).is_file(), name
    cycles = pd.read_csv(out / "cycles.tsv", sep="\t")
    assert len(cycles) == 3
    act = pd.read_parquet(out / "activations.parquet")
    assert sorted(act["cycle"].unique()) == [1, 2, 3]
    assert (tiny_run / "results" / "logs" / "preprocess" / "T01.log").is_file()


def test_provenance_manifest_is_the_last_output(tiny_run) -> None:
    manifest = json.loads((tiny_run / "results" / "provenance.json").read_text())
    made = {p: r["rule"] for p, r in manifest["outputs"].items()}
    for name in ("activations.parquet", "cycles.tsv", "qc.png", "report.json"):
        assert made[f"results/preprocessed/T01/{name}"] == "preprocess"
    assert "data/raw/T01/trial01.csv" in manifest["inputs"]


def test_bad_sheet_is_a_clear_error_without_traceback(repo, synth_config, tmp_path) -> None:
    workdir = make_tiny_study(repo, synth_config, tmp_path)
    sheet = workdir / "config" / "participants.tsv"
    sheet.write_text(sheet.read_text().replace("BIClong=Biceps_EMG", "BICEPS=Biceps_EMG"))
    proc = run_snakemake(repo, workdir, "-n")
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "participants.tsv" in output and "BICEPS" in output and "channels" in output
    assert "Traceback" not in output


def test_screening_outputs(tiny_run) -> None:
    out = tiny_run / "results" / "screening"
    for name in (
        "screening.tsv",
        "summary.tsv",
        "representative.txt",
        "selection.md",
        "heatmap.png",
        "selected_cycles.tsv",
    ):
        assert (out / name).is_file(), name
    table = pd.read_csv(out / "screening.tsv", sep="\t", keep_default_na=False)
    assert set(table["participant_id"]) == {"T01"}
    # the forward-dynamics criterion is not evaluated before the engine lands, and never reported as passed
    fd = table[table["family"] == "forward_dynamics"]
    assert len(fd) == 3 and set(fd["status"]) == {"not_evaluated"}
    assert set(table["status"]) <= {"pass", "not_evaluated"}
    selected = pd.read_csv(out / "selected_cycles.tsv", sep="\t")
    assert list(selected.columns) == [
        "participant_id",
        "trial",
        "cycle",
        "initial_angle_deg",
        "distance_to_median",
    ]
    assert selected["participant_id"].tolist() == ["T01"] and selected["cycle"].iloc[0] in (1, 2, 3)
    lines = (out / "representative.txt").read_text().splitlines()
    assert lines[0] == "T01" and "flagged: false" in lines
    assert (tiny_run / "results" / "logs" / "screening" / "screening.log").is_file()
