"""End to end: real-lab recordings added to a finished study through config/participants.tsv alone (issue 14).

Three participants join the tiny study (its twin T01 already run):

- ``L01``: a loaded recording (2 kg in the hand, tests/fixtures/lab_loaded) in a mixed-rate export: 1000 Hz
  EMG of three muscles beside a 50 Hz goniometer in raw ADC counts and a 200 Hz auxiliary channel, CRLF, a
  trailing empty row; the sheet gives the channel rates, the two-point goniometer calibration and the load.
- ``L02``: EMG only, two muscles in a MATLAB struct (tests/fixtures/lab_exports/emg_only.mat), no goniometer:
  segmented from the EMG, started from the sheet's start angle, paper mode only.
- ``L03``: the same file with the biceps alone, so the co-activation scenarios (triceps) cannot act: they are
  simulated and marked not applicable, never scored.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from conftest import png_figures_only, run_snakemake

pytestmark = pytest.mark.workflow

HERE = Path(__file__).resolve().parent
LOADED = HERE / "fixtures" / "lab_loaded" / "loaded_mixed_rate.csv"
EMG_ONLY = HERE / "fixtures" / "lab_exports" / "emg_only.mat"
NEW = ("L01", "L02", "L03")
#: Rows added to the sheet (columns not given are empty): the three lab participants.
ROWS = [
    {
        "participant_id": "L01",
        "sex": "F",
        "trials": "data/raw/L01/loaded_mixed_rate.csv",
        "format": "csv",
        "sampling_rate_hz": "1000",
        "channel_rates": "Gonio=50;Aux=200",
        "channels": "BIClong=Biceps;TRIlong=Triceps;BRD=Brachiorad",
        "angle_channel": "Gonio",
        "angle_unit": "raw",
        "angle_calibration": "2048=0,3072.2=90",
        "segmentation": "angle",
        "hand_load_kg": "2",
        "hand_load_distance_m": "0.30",
    },
    {
        "participant_id": "L02",
        "sex": "M",
        "trials": "data/raw/L02/emg_only.mat",
        "format": "mat",
        "sampling_rate_hz": "2000",
        "channels": "BIClong=data.Biceps;TRIlong=data.Triceps",
        "segmentation": "emg",
        "start_angle_deg": "15",
        "forearm_scale": "0.95",
        "forearm_mass_kg": "1.4",
    },
    {
        "participant_id": "L03",
        "sex": "X",
        "age_years": "40",
        "trials": "data/raw/L03/emg_only.mat",
        "format": "mat",
        "sampling_rate_hz": "2000",
        "channels": "BIClong=data.Biceps",
        "segmentation": "emg",
    },
]


def _planned(proc: subprocess.CompletedProcess) -> list[dict[str, str]]:
    """The jobs of a ``snakemake -n`` run: rule and wildcards (``participant``, ``mode``, ... if any)."""
    jobs: list[dict[str, str]] = []
    for line in (proc.stdout + proc.stderr).splitlines():
        if found := re.match(r"^\s*(?:local)?rule (\S+):$", line):
            jobs.append({"rule": found.group(1)})
        elif jobs and (found := re.match(r"^\s+wildcards: (.*)$", line)):
            jobs[-1].update(dict(item.split("=", 1) for item in found.group(1).split(", ")))
    return jobs


@pytest.fixture(scope="module")
def lab_study(repo, tiny_study, tmp_path_factory) -> tuple[Path, subprocess.CompletedProcess]:
    """The finished tiny study with L01-L03 added to its sheet; the dry run before, then the real run."""
    work = tmp_path_factory.mktemp("lab") / "study"
    shutil.copytree(tiny_study, work, symlinks=True)
    for pid, source in (("L01", LOADED), ("L02", EMG_ONLY), ("L03", EMG_ONLY)):
        (work / "data" / "raw" / pid).mkdir(parents=True)
        shutil.copy(source, work / "data" / "raw" / pid / source.name)
    sheet_path = work / "config" / "participants.tsv"
    sheet = pd.read_csv(sheet_path, sep="\t", dtype=str, keep_default_na=False)
    sheet = pd.concat([sheet, pd.DataFrame(ROWS)], ignore_index=True).fillna("")
    sheet.to_csv(sheet_path, sep="\t", index=False)
    png_figures_only(work)
    dry = run_snakemake(repo, work, "-n")
    assert dry.returncode == 0, dry.stdout[-3000:] + dry.stderr[-3000:]
    # 3 participants' preprocessing, L01's calibration, 4 simulation jobs and the cohort-wide jobs: ~7 min
    # on 2 idle cores, more on a shared machine
    proc = run_snakemake(repo, work, timeout_s=2400)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    return work, dry


def test_adding_participants_runs_only_their_jobs(lab_study) -> None:
    """Each job depends on its own participant's sheet row: T01's preprocessing, cycle selection, calibration
    and simulations are not re-run; the cohort-wide jobs are."""
    _, dry = lab_study
    jobs = _planned(dry)
    per_participant = [j for j in jobs if "participant" in j]
    assert {j["participant"] for j in per_participant} == set(NEW), per_participant
    rules = {(j["rule"], j["participant"]) for j in per_participant}
    assert {("preprocess", p) for p in NEW} <= rules and {("select_cycle", p) for p in NEW} <= rules
    assert {p for r, p in rules if r == "calibrate"} == {"L01"}  # only L01 has a goniometer
    modes = {(j["participant"], j["mode"]) for j in jobs if j["rule"] == "simulate"}
    assert modes == {("L01", "paper"), ("L01", "calibrated"), ("L02", "paper"), ("L03", "paper")}
    cohort = {j["rule"] for j in jobs if "participant" not in j}
    assert "screening" in cohort and "outcomes" in cohort and "provenance" in cohort


def _healthy_against_measured(work: Path, mode: str) -> tuple[float, float]:
    """RMS (deg) and r of L01's healthy simulation against its recorded angle on the selected cycle."""
    selected = pd.read_csv(
        work / "results" / "screening" / "cycles" / "L01.tsv", sep="\t", dtype={"trial": str}
    )
    act = pd.read_parquet(work / "results" / "preprocessed" / "L01" / "activations.parquet")
    row = selected.iloc[0]
    cycle = act[(act["trial"] == row["trial"]) & (act["cycle"] == int(row["cycle"]))]
    sim = pd.read_parquet(work / "results" / "simulations" / mode / "L01" / "healthy.parquet")
    measured = np.interp(sim["time_s"], cycle["time_s"] - cycle["time_s"].iloc[0], cycle["angle_deg"])
    simulated = sim["angle_deg"].to_numpy()
    rms = float(np.sqrt(np.mean((simulated - measured) ** 2)))
    return rms, float(np.corrcoef(simulated, measured)[0, 1])


def test_loaded_mixed_rate_recording_is_read_calibrated_and_tracked(lab_study) -> None:
    work, _ = lab_study
    report = json.loads((work / "results" / "preprocessed" / "L01" / "report.json").read_text())
    trial = report["trials"][0]
    assert trial["sampling_rate_hz"] == 1000 and trial["trailing_empty_rows"] == 1
    act = pd.read_parquet(work / "results" / "preprocessed" / "L01" / "activations.parquet")
    # the calibrated counts are degrees of a 4-cycle flexion to ~85 deg (the twin's truth: peaks 81-89 deg)
    assert 78.0 < act["angle_deg"].max() < 92.0 and act["cycle"].nunique() == 4
    sim = pd.read_parquet(work / "results" / "simulations" / "calibrated" / "L01" / "healthy.parquet")
    meta = json.loads(
        pq_metadata(work / "results" / "simulations" / "calibrated" / "L01" / "healthy.parquet")
    )
    assert meta["model_overrides"] == {"hand_load_kg": 2.0, "hand_load_distance_m": 0.3}
    assert meta["initial_angle_source"] == "recorded"
    fit = json.loads((work / "results" / "calibration" / "L01" / "report.json").read_text())
    assert fit["model_overrides"] == meta["model_overrides"]
    results = {mode: _healthy_against_measured(work, mode) for mode in ("paper", "calibrated")}
    print(
        "L01 (2 kg in the hand) healthy vs measured angle: "
        + ", ".join(f"{mode} RMS {rms:.2f} deg, r {r:.3f}" for mode, (rms, r) in results.items())
    )
    rms, r = results["calibrated"]
    # the calibrated, loaded model follows the loaded recording; the paper's mapping throws the arm to the
    # range limits. Measured (2 calibration cycles of 4, brachialis not recorded, 50 Hz goniometer): paper
    # RMS 54.2 deg, r 0.60; calibrated 10.5 deg, r 0.946 (held-out cycles 7.9 and 12.9 deg) -- well short of
    # the unloaded twin's 1.6-2.7 deg (docs/notes/io.md)
    assert rms < 15.0 and r > 0.9 and rms < results["paper"][0] / 3, results
    assert len(sim) > 100


def pq_metadata(path: Path) -> str:
    """The ``emgsim`` key-value metadata of a parquet file (JSON text)."""
    import pyarrow.parquet as pq

    return pq.read_schema(path).metadata[b"emgsim"].decode()


def test_emg_only_participant_starts_from_its_start_angle(lab_study) -> None:
    work, _ = lab_study
    row = pd.read_csv(work / "results" / "screening" / "cycles" / "L02.tsv", sep="\t").iloc[0]
    assert row["initial_angle_source"] == "participants sheet" and row["initial_angle_deg"] == 15.0
    l03 = pd.read_csv(work / "results" / "screening" / "cycles" / "L03.tsv", sep="\t").iloc[0]
    assert l03["initial_angle_source"] == "config simulation.start_angle_deg"
    sim = pd.read_parquet(work / "results" / "simulations" / "paper" / "L02" / "healthy.parquet")
    assert sim["angle_deg"].iloc[0] == pytest.approx(15.0)
    # L02's forearm is scaled (sheet forearm_scale, forearm_mass_kg): in the metadata and the exported model
    meta = json.loads(pq_metadata(work / "results" / "simulations" / "paper" / "L02" / "healthy.parquet"))
    assert meta["model_overrides"] == {"forearm_scale": 0.95, "forearm_mass_kg": 1.4}
    osim = (work / "results" / "opensim" / "L02" / "model.osim").read_text(encoding="utf-8")
    assert "r_ulna_radius_hand x0.95, forearm + hand mass set to 1.4 kg" in osim
    assert "<mass>1.4</mass>" in osim
    assert not (work / "results" / "simulations" / "calibrated" / "L02").exists()
    representative = (work / "results" / "screening" / "representative.txt").read_text().splitlines()[0]
    assert representative not in ("L02", "L03")  # no goniometer: cannot represent the kinematic claims


def test_scenario_on_unrecorded_muscles_is_marked_not_scored(lab_study) -> None:
    work, _ = lab_study
    mqi = pd.read_csv(work / "results" / "outcomes" / "paper" / "mqi.tsv", sep="\t", keep_default_na=False)
    l03 = mqi[mqi["participant_id"] == "L03"]
    coact = l03[l03["family"] == "coactivation"]
    marked = coact[coact["scenario"] != "healthy"]
    assert len(marked) == 3 and (marked["applicable"].astype(str) == "False").all()
    assert marked["not_applicable_reason"].str.contains("TRIlong").all()
    assert (marked["mqi"] == "").all()  # NaN: not scored
    others = mqi[(mqi["participant_id"] != "L03") & (mqi["scenario"] != "healthy")]
    assert (others["applicable"].astype(str) == "True").all()
    cohort = pd.read_csv(work / "results" / "tables" / "paper" / "table4_cohort.csv")
    n = cohort.set_index("scenario")["n"]
    assert n["coactivation_20"] == 3 and n["weakness_20"] == 4  # L03's co-activation left out of the cohort
    note = (work / "results" / "tables" / "paper" / "table4_cohort.md").read_text()
    assert "Not applicable, left out" in note and "L03 coactivation_20" in note
