"""End-to-end: the Snakemake workflow on a tiny config (one synthetic participant, one short trial)."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import yaml
from conftest import make_tiny_study, png_figures_only, run_snakemake, set_figure_formats

pytestmark = pytest.mark.workflow


@pytest.fixture(scope="module")
def tiny_run(tiny_study):
    return tiny_study


def test_preprocessing_outputs(tiny_run) -> None:
    out = tiny_run / "results" / "preprocessed" / "T01"
    for name in ("activations.parquet", "cycles.tsv", "qc.png", "report.json", "screening_metrics.tsv"):
        assert (out / name).is_file(), name
    cycles = pd.read_csv(out / "cycles.tsv", sep="\t")
    assert len(cycles) == 4  # the tiny twin trial's 4 cycles, all found
    act = pd.read_parquet(out / "activations.parquet")
    assert sorted(act["cycle"].unique()) == [1, 2, 3, 4]
    assert (tiny_run / "results" / "logs" / "preprocess" / "T01.log").is_file()


def test_provenance_manifest_is_the_last_output(tiny_run) -> None:
    manifest = json.loads((tiny_run / "results" / "provenance.json").read_text())
    made = {p: r["rule"] for p, r in manifest["outputs"].items()}
    for name in ("activations.parquet", "cycles.tsv", "qc.png", "report.json", "screening_metrics.tsv"):
        assert made[f"results/preprocessed/T01/{name}"] == "preprocess"
    assert "data/raw/T01/trial01.csv" in manifest["inputs"]


def test_bad_sheet_is_a_clear_error_without_traceback(repo, tiny_raw, tmp_path) -> None:
    workdir = make_tiny_study(repo, tiny_raw, tmp_path)
    sheet = workdir / "config" / "participants.tsv"
    sheet.write_text(sheet.read_text().replace("BIClong=Biceps_EMG", "BICEPS=Biceps_EMG"))
    proc = run_snakemake(repo, workdir, "-n")
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "participants.tsv" in output and "BICEPS" in output and "channels" in output
    assert "Traceback" not in output


def test_bad_model_file_is_a_clear_error_before_any_job(repo, tiny_raw, tmp_path) -> None:
    """config/model.yaml is validated when the workflow starts (issue 15): one line naming the file and the
    key, no job planned, no traceback."""
    workdir = make_tiny_study(repo, tiny_raw, tmp_path)
    model = workdir / "config" / "model.yaml"
    model.write_text(
        model.read_text().replace("max_isometric_force_n: 624.3", "max_isometric_force_n: -624.3")
    )
    proc = run_snakemake(repo, workdir, "-n")
    output = proc.stdout + proc.stderr
    assert proc.returncode != 0
    assert "model.yaml" in output and "muscles.BIClong.max_isometric_force_n" in output, output[-2000:]
    assert "Traceback" not in output and "Job stats" not in output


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
    # the forward-dynamics criterion is judged on the healthy baseline of the active mode (calibrated): on the
    # digital-twin participant it stays inside the range, and the data are dynamically consistent, so every
    # criterion passes and the study runs unflagged (screening.allow_flagged: false, the shipped default)
    fd = table[table["family"] == "forward_dynamics"]
    assert set(fd["status"]) == {"pass"}, fd
    assert fd["note"].str.startswith("calibrated-mode baseline").all(), fd["note"]
    dc = table[table["family"] == "dynamic_consistency"]
    assert dc["criterion"].tolist() == ["moment_corr"] and dc["status"].tolist() == ["pass"], dc
    assert float(dc["value"].iloc[0]) > 0.8
    assert set(table["status"]) == {"pass"}, table[table["status"] != "pass"]
    representative = (out / "representative.txt").read_text()
    assert representative.startswith("T01\n") and "flagged: false" in representative
    selected = pd.read_csv(out / "selected_cycles.tsv", sep="\t")
    assert list(selected.columns) == [
        "participant_id",
        "trial",
        "cycle",
        "initial_angle_deg",
        "distance_to_median",
        "initial_angle_source",
    ]
    assert selected["participant_id"].tolist() == ["T01"] and selected["cycle"].iloc[0] in (1, 2, 3, 4)
    assert (tiny_run / "results" / "logs" / "screening" / "screening.log").is_file()


NEW_FAMILY = """
  spastic_tremor:
    description: Spastic flexors with a superimposed 5 Hz tremor (not in the paper; test of the language).
    levels:
      - name: spastic_tremor_mild
        level_label: mild
        operators:
          - {op: spasticity, muscles: [BIClong, BRA, BRD], tonic_level: 0.05, phasic_gain: 1.1,
             modulation_depth: 0.8}
          - {op: tremor, phase_deg: {BIClong: 0, BRD: 0, TRIlong: 180}, amplitude: 0.3, frequency_hz: 5.0,
             windows_pct: [[20, 60], [60, 85]], edge_width_pct: 5}
"""


def _planned_jobs(proc: subprocess.CompletedProcess) -> dict[str, int]:
    """Rule -> job count of a `snakemake -n` run (its 'Job stats' table)."""
    lines = (proc.stdout + proc.stderr).splitlines()
    start = next(i for i, line in enumerate(lines) if line.startswith("Job stats"))
    jobs = {}
    for line in lines[start + 3 :]:
        parts = line.split()
        if len(parts) != 2 or not parts[1].isdigit() or parts[0] == "total":
            break
        jobs[parts[0]] = int(parts[1])
    return jobs


def test_every_rule_script_dispatches_to_a_step(repo) -> None:
    """workflow/scripts/run.py serves every rule with a script; each has a step with the one convention."""
    import inspect

    from emgsim.pipeline.rules import step_for_rule

    text = "\n".join(p.read_text() for p in sorted((repo / "workflow" / "rules").glob("*.smk")))
    scripts = set(re.findall(r"script:\s*\n\s*\"([^\"]+)\"", text))
    assert scripts == {"../scripts/run.py"}, scripts
    for name in re.findall(r"^rule (\w+):", text, flags=re.M):
        if name in ("all", "rulegraph"):  # no script: a target and a shell command
            continue
        params = inspect.signature(step_for_rule(name)).parameters
        assert list(params) == ["inputs", "outputs", "params", "wildcards", "config"], name
    with pytest.raises(LookupError):
        step_for_rule("no_such_rule")


def _planned_job_details(proc: subprocess.CompletedProcess) -> list[dict]:
    """The jobs of a `snakemake -n` run as printed: rule, group (or None), inputs, outputs, resources (no
    tmpdir)."""
    jobs: list[dict] = []
    group = None
    for line in (proc.stdout + proc.stderr).splitlines():
        if re.match(r"^\[.*\]", line):  # a job or group job starts (unindented)
            found = re.search(r"Group job (\S+)", line)
            group = found.group(1) if found else None
        elif found := re.match(r"^(\s*)(?:local)?rule (\S+):$", line):
            jobs.append(
                {
                    "rule": found.group(2),
                    "group": group if found.group(1) else None,
                    "input": [],
                    "output": [],
                    "resources": {},
                }
            )
        elif jobs and (found := re.match(r"^\s+(input|output): (.*)$", line)):
            jobs[-1][found.group(1)] = found.group(2).split(", ")
        elif jobs and (found := re.match(r"^\s+resources: (.*)$", line)):
            pairs = (item.split("=", 1) for item in found.group(1).split(", "))
            jobs[-1]["resources"] = {k: v for k, v in pairs if k != "tmpdir"}
    return jobs


def test_only_preprocess_reads_raw_data(repo, tiny_raw, tmp_path) -> None:
    """Raw recordings enter the workflow through rule preprocess alone (it also measures the screening
    metrics); the provenance rule declares them only to hash them into the manifest."""
    workdir = make_tiny_study(repo, tiny_raw, tmp_path)
    raw = sorted(str(p.relative_to(workdir)) for p in (workdir / "data" / "raw").rglob("*") if p.is_file())
    proc = run_snakemake(repo, workdir, "-n", "--forceall")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = _planned_job_details(proc)
    readers = {job["rule"] for job in jobs if any(Path(f).is_relative_to("data/raw") for f in job["input"])}
    assert readers == {"preprocess", "provenance"}, readers
    trials = {f for job in jobs if job["rule"] == "preprocess" for f in job["input"]}
    assert "data/raw/T01/trial01.csv" in trials and "data/raw/T01/trial01.csv" in raw
    screening = [job for job in jobs if job["rule"] in ("select_cycle", "screening")]
    assert len(screening) == 2
    for job in screening:
        assert "results/preprocessed/T01/screening_metrics.tsv" in job["input"], job


def test_a_new_family_is_simulated_by_the_jobs_of_the_others(repo, tiny_raw, tmp_path) -> None:
    """A family added in config/scenarios.yaml is simulated by the one simulation job per mode x participant,
    with its resources and Slurm group; resources live in the rules, not in a profile listing rule names."""
    workdir = make_tiny_study(repo, tiny_raw, tmp_path)
    scenarios = workdir / "config" / "scenarios.yaml"
    marker = "\nfamilies:\n"
    scenarios.write_text(scenarios.read_text().replace(marker, marker + NEW_FAMILY.lstrip("\n") + "\n", 1))
    proc = run_snakemake(repo, workdir, "-n", "--forceall")
    assert proc.returncode == 0, proc.stderr[-3000:]
    simulate = [job for job in _planned_job_details(proc) if job["rule"].startswith("simulate")]
    assert {job["rule"] for job in simulate} == {"simulate"} and len(simulate) == 2, simulate  # per mode
    for job in simulate:
        outputs = {Path(f).name for f in job["output"]}
        assert {"healthy.parquet", "weakness_20.parquet", "spastic_tremor_mild.parquet"} <= outputs, job
        assert {"spastic_tremor_mild.sto", "spastic_tremor_mild_states.sto"} <= outputs, job
        assert job["group"] == "simulations" and {"mem_mb", "runtime"} <= set(job["resources"]), job
    profile = (repo / "profiles" / "default" / "config.yaml").read_text()
    assert "set-resources" not in profile and "set-threads" not in profile


def test_paper_figure_formats_come_from_the_config(repo, tiny_raw, tmp_path) -> None:
    """config figure_formats: [png, svg] plans every paper figure as png and svg, and no pdf."""
    workdir = make_tiny_study(repo, tiny_raw, tmp_path)
    set_figure_formats(workdir, ["png", "svg"])
    proc = run_snakemake(repo, workdir, "-n", "--forceall")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = [job for job in _planned_job_details(proc) if job["rule"] == "paper_figures"]
    assert len(jobs) == 2  # one per excitation mode
    for job in jobs:
        outputs = sorted(Path(f).name for f in job["output"])
        names = {Path(f).stem for f in outputs}
        assert len(names) == 22 and outputs == sorted(f"{n}.{fmt}" for n in names for fmt in ("png", "svg"))


def test_a_new_family_and_level_rerun_the_simulations_only(repo, tiny_study, tmp_path) -> None:
    """Issue 5: a new family (and a new level) through config/scenarios.yaml alone. The simulation jobs
    re-run (one per mode: every scenario of the participant, so the existing ones come out the same) and what
    depends on them; preprocessing, cycle selection and calibration do not."""
    copy = tmp_path / "extended"
    shutil.copytree(tiny_study, copy, symlinks=True)
    png_figures_only(copy)
    scenarios = copy / "config" / "scenarios.yaml"
    text = scenarios.read_text()
    marker = "\nfamilies:\n"
    assert marker in text
    scenarios.write_text(text.replace(marker, marker + NEW_FAMILY.lstrip("\n") + "\n", 1))
    proc = run_snakemake(repo, copy, "-n")
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    jobs = _planned_jobs(proc)
    assert jobs["simulate"] == 2, jobs  # one per excitation mode
    assert not {"preprocess", "select_cycle", "calibrate", "opensim_model"} & set(jobs), jobs
    proc = run_snakemake(repo, copy)
    assert proc.returncode == 0, proc.stderr[-4000:]
    for mode in ("paper", "calibrated"):
        runs = copy / "results" / "simulations" / mode / "T01"
        sim = pd.read_parquet(runs / "spastic_tremor_mild.parquet")
        assert len(sim) > 100 and sim["angle_deg"].notna().all()
        for name in ("healthy", "weakness_60", "tremor_20"):  # re-simulated: the same tables as before
            before = pd.read_parquet(tiny_study / runs.relative_to(copy) / f"{name}.parquet")
            pd.testing.assert_frame_equal(pd.read_parquet(runs / f"{name}.parquet"), before, check_exact=True)
        mqi = pd.read_csv(copy / "results" / "outcomes" / mode / "mqi.tsv", sep="\t")
        assert "spastic_tremor_mild" in set(mqi["scenario"])


def test_paper_tables_and_all_thirteen_figures(tiny_run) -> None:
    """Issue 6: the tiny run regenerates the paper's tables and Figures 1-13 from results."""
    for mode in ("paper", "calibrated"):
        tables = tiny_run / "results" / "tables" / mode
        for n in (1, 2, 3, 4):
            for fmt in ("csv", "md", "tex"):
                assert (tables / f"table{n}.{fmt}").stat().st_size > 0, (mode, n, fmt)
        assert (tables / "table3.md").read_text().startswith(f"Excitation mode: {mode} ")
        assert json.loads((tables / "metadata.json").read_text())["excitation_mode"] == mode
        table3 = pd.read_csv(tables / "table3.csv")
        assert list(table3["condition"]) == ["healthy", "weakness_20", "weakness_40", "weakness_60"]
        assert table3["peak_flexion_deg_paper"].tolist() == [85.18, 64.83, 53.67, 43.69]
        figures = tiny_run / "results" / "figures" / mode
        for n in range(1, 14):
            for fmt in ("png", "pdf"):
                assert (figures / f"figure{n:02d}.{fmt}").stat().st_size > 1000, (mode, n, fmt)
    comparison = (tiny_run / "results" / "paper" / "comparison.md").read_text()
    assert "- **paper mode**:" in comparison and "- **calibrated mode**:" in comparison
    claims = pd.read_csv(tiny_run / "results" / "paper" / "comparison.tsv", sep="\t")
    assert {"paper_value", "paper_reproduced", "calibrated_value", "calibrated_reproduced"} <= set(claims)
    # the healthy calibrated baseline passes screening, so the tiny study is not flagged
    assert "Flagged dataset" not in comparison


def test_calibration_and_both_modes(tiny_run) -> None:
    """Issue 13: rule calibrate fits the tiny participant on 2 cycles and tracks the 2 held-out cycles; the
    calibrated simulations use exactly that mapping, applied after the scenario operators; the paper-mode
    ones the normalised envelopes (the paper's mapping)."""
    from emgsim import MUSCLES
    from emgsim.datafiles import read_parquet
    from emgsim.pipeline.calibrate import read_mapping
    from emgsim.study.excitation import apply_mapping

    out = tiny_run / "results" / "calibration" / "T01"
    params = pd.read_csv(out / "parameters.tsv", sep="\t")
    assert params["parameter"].tolist() == ["gain", "gain", "shape_a", "delay_s"]
    assert params["group"].tolist() == ["flexors", "extensors", "*", "*"]
    assert (params["value"] >= params["lower_bound"]).all() and (
        params["value"] <= params["upper_bound"]
    ).all()
    held = pd.read_csv(out / "held_out.tsv", sep="\t", keep_default_na=False)
    assert held["role"].tolist() == ["calibration"] * 2 + ["held_out"] * 2
    assert (held["r"] >= 0.99).all() and (held["rms_deg"] < 3.0).all(), held
    report = json.loads((out / "report.json").read_text())
    assert report["calibration_cycles"] == [["trial01", 1], ["trial01", 2]]
    assert report["unrecorded_muscles"] == {} and report["held_out"]["n_cycles"] == 2
    assert (out / "held_out.png").stat().st_size > 10_000
    mapping = read_mapping(out / "parameters.tsv")
    sims = tiny_run / "results" / "simulations"
    calibrated = read_parquet(sims / "calibrated" / "T01" / "healthy.parquet")[1]["excitation_mapping"]
    assert calibrated["mode"] == "calibrated" and calibrated["delay_s"] == mapping.delay_s
    assert calibrated["gains"] == {m: mapping.gain(m) for m in MUSCLES}
    paper = read_parquet(sims / "paper" / "T01" / "healthy.parquet")[1]["excitation_mapping"]
    assert paper == {"mode": "paper", "gains": {}, "shape_a": 0.0, "delay_s": 0.0}
    scen = tiny_run / "results" / "scenarios"
    envelopes = read_parquet(scen / "paper" / "T01" / "weakness_40.parquet")[0]
    excitations = read_parquet(scen / "calibrated" / "T01" / "weakness_40.parquet")[0]
    expected = apply_mapping(
        envelopes["time_s"].to_numpy(), {m: envelopes[m].to_numpy() for m in MUSCLES}, mapping
    )
    for m in MUSCLES:
        assert np.array_equal(excitations[m].to_numpy(), expected[m]), m
    # the calibrated healthy baseline stays off the range limits; the paper-mode one is thrown to a limit
    angle = {
        mode: read_parquet(sims / mode / "T01" / "healthy.parquet")[0]["angle_deg"]
        for mode in ("paper", "calibrated")
    }
    assert angle["calibrated"].max() < 120.0 < angle["paper"].max()


def test_a_participant_without_an_angle_runs_in_paper_mode_only(repo, tiny_raw, tmp_path) -> None:
    """Issue 13: no goniometer, no calibration: the workflow says so and plans paper-mode jobs only."""
    workdir = make_tiny_study(repo, tiny_raw, tmp_path)
    sheet = workdir / "config" / "participants.tsv"
    table = pd.read_csv(sheet, sep="\t", dtype=str, keep_default_na=False)
    table["angle_channel"], table["segmentation"] = "", "emg"
    table.to_csv(sheet, sep="\t", index=False)
    proc = run_snakemake(repo, workdir, "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "participant T01 has no angle channel" in proc.stderr and "paper mode only" in proc.stderr
    jobs = _planned_jobs(proc)
    assert "calibrate" not in jobs, jobs
    assert {rule: n for rule, n in jobs.items() if rule.startswith("simulate")} == {"simulate": 1}
    assert jobs["outcomes"] == 1 and jobs["paper_tables"] == 1 and jobs["paper_figures"] == 1


def test_switching_the_active_mode_reruns_screening_not_the_simulations(repo, tiny_study, tmp_path) -> None:
    """Both modes are always simulated: a new active mode only changes which baseline screening judges."""
    copy = tmp_path / "switched"
    shutil.copytree(tiny_study, copy, symlinks=True)
    config_file = copy / "config" / "config.yaml"
    config = yaml.safe_load(config_file.read_text())
    config["excitation_mapping"]["mode"] = "paper"  # (a real run then needs screening.allow_flagged: true)
    config_file.write_text(yaml.safe_dump(config, sort_keys=False))
    proc = run_snakemake(repo, copy, "-n")
    assert proc.returncode == 0, proc.stderr[-3000:]
    jobs = _planned_jobs(proc)
    assert "screening" in jobs, jobs
    assert "calibrate" not in jobs and "simulate" not in jobs, jobs
