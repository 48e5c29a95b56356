"""Digital-twin cohort (emgsim.synth.twin): files the pipeline reads, truth consistent with the engine."""

from __future__ import annotations

import copy
import hashlib

import numpy as np
import pandas as pd
import pytest

from emgsim import FLEXORS, MUSCLES
from emgsim.biomech.model import load_model
from emgsim.biomech.simulate import SimulationOptions, simulate
from emgsim.biomech.tracking import ReplayError
from emgsim.config import config_block
from emgsim.emg import readers
from emgsim.emg import sheet as sheets
from emgsim.emg.preprocess import SegmentationSpec, segment_cycles_from_angle
from emgsim.study.excitation import ExcitationMapping, apply_mapping
from emgsim.synth.twin import (
    TwinConfigError,
    load_config,
    mapping_from_parameters,
    read_parameters,
    target_angle_deg,
    validate_config,
    write_cohort,
)


def _tiny(repo) -> dict:
    """1 participant, 1 trial, 2 short cycles, no JIT (fast)."""
    cfg = copy.deepcopy(load_config(repo / "config" / "twin.yaml"))
    cfg["participants"] = [{"id": "T01", "sex": "F", "age_years": 22, "n_trials": 1, "format": "csv"}]
    cfg["cycles_per_trial"] = [2, 2]
    cfg["movement"].update(
        cycle_duration_s=0.7,
        cycle_duration_range_s=[0.3, 1.0],
        peak_angle_deg=40.0,
        rest_s=0.4,
        pause_s=[0.25, 0.3],
    )
    cfg["participant_variability"]["duration_sd_s"] = 0.0
    cfg["tracking"]["jit"] = False
    cfg["model"] = str(repo / "config" / "model.yaml")  # the cohort is written outside the repository
    return cfg


@pytest.fixture(scope="module")
def tiny_cfg(repo) -> dict:
    return _tiny(repo)


@pytest.fixture(scope="module")
def cohort(tiny_cfg, tmp_path_factory):
    root = tmp_path_factory.mktemp("twin")
    out = root / "raw"
    sheet, report = write_cohort(tiny_cfg, out, repo_root=root)
    return root, out, sheet, report


def _files(folder):
    return sorted(p.relative_to(folder) for p in folder.rglob("*") if p.is_file())


def test_files_are_readable_by_the_pipeline(cohort) -> None:
    root, out, _, report = cohort
    sheet = sheets.load_participants(out / "participants.tsv", root=root)
    (rec,) = readers.read_participant(sheet.loc["T01"], root=root, max_gap_samples=10)
    assert set(rec.emg_mv) == set(MUSCLES) and rec.sampling_rate_hz == 2000
    spec = SegmentationSpec.from_config(config_block({}, "segmentation"))
    cycles = segment_cycles_from_angle(rec.angle_deg, sampling_rate_hz=2000, spec=spec)
    assert len(cycles) == 2 == len(report)
    truth_cycles = pd.read_csv(out / "T01" / "truth" / "cycles.tsv", sep="\t")
    np.testing.assert_allclose(cycles["start_s"], truth_cycles["start_s"], atol=0.15)
    assert (truth_cycles["replay_rms_deg"] < 0.01).all()
    # the tiny 0.7 s cycles are fast: with the model's 0.01 excitation floor (= the flexors' tonic rest level)
    # the tracker cannot relax the flexors below rest on the way down; measured 0.79 and 0.38 deg (0.03 deg
    # without the floor)
    assert (truth_cycles["tracking_rms_deg"] < 1.0).all()


def test_truth_holds_the_true_parameters_within_the_calibration_bounds(cohort) -> None:
    _, out, _, _ = cohort
    params = read_parameters(out / "T01" / "truth" / "parameters.yaml")
    mapping = mapping_from_parameters(params)
    assert -3.0 <= mapping.shape_a < 0.0 and 0.0 <= mapping.delay_s <= 0.1
    for m in MUSCLES:
        assert 0.005 <= mapping.gain(m) <= 1.0
        assert 0.005 <= params["normalised_gains"][m] <= 1.0
    assert len({mapping.gain(m) for m in FLEXORS}) == 1  # one flexor-group gain (no spread configured)


def test_normalised_true_drive_mapped_with_the_true_parameters_gives_back_the_excitations(cohort) -> None:
    _, out, _, _ = cohort
    truth = pd.read_csv(out / "T01" / "truth" / "trial01.csv.gz")
    params = read_parameters(out / "T01" / "truth" / "parameters.yaml")
    true = mapping_from_parameters(params)
    t = truth["time_s"].to_numpy()
    drive = {m: truth[f"drive_{m}"].to_numpy() for m in MUSCLES}
    # the pipeline's normalisation: each envelope divided by its maximum across the participant's trials
    peak = {m: drive[m].max() for m in MUSCLES}
    normalised = {m: drive[m] / peak[m] for m in MUSCLES}
    scaled = ExcitationMapping(
        gains={m: true.gain(m) * peak[m] for m in MUSCLES}, shape_a=true.shape_a, delay_s=true.delay_s
    )
    u = apply_mapping(t, normalised, scaled)
    for m in MUSCLES:
        np.testing.assert_allclose(u[m], truth[f"excitation_{m}"], rtol=1e-6, atol=1e-9, err_msg=m)
    # net flexor drive sum g_m e_m is the same with and without the normalisation
    net_raw = sum(true.gain(m) * drive[m] for m in FLEXORS)
    net_norm = sum(scaled.gain(m) * normalised[m] for m in FLEXORS)
    np.testing.assert_allclose(net_norm, net_raw, rtol=1e-12)
    assert truth["excitation_BIClong"].max() > 3 * truth["excitation_BIClong"].iloc[0]  # the flexors burst


def test_recorded_angle_is_the_engine_replay_of_the_hidden_excitations(cohort, repo) -> None:
    root, out, _, _ = cohort
    truth = pd.read_csv(out / "T01" / "truth" / "trial01.csv.gz")
    params = read_parameters(out / "T01" / "truth" / "parameters.yaml")
    model = load_model(repo / "config" / "model.yaml")
    df = simulate(
        model,
        time_s=truth["time_s"].to_numpy(),
        excitation={m: truth[f"excitation_{m}"].to_numpy() for m in MUSCLES},
        initial_angle_deg=params["rest"]["angle_deg"],
        options=SimulationOptions.from_model(model),
    )
    np.testing.assert_allclose(df["angle_deg"], truth["angle_deg"], atol=1e-3)
    # ... and it follows the physiological target
    # (the tiny config's fast 0.7 s cycles: 0.53 deg RMS over the trial with the model's 0.01 excitation
    # floor, see test_files_are_readable_by_the_pipeline)
    assert np.sqrt(np.mean((truth["angle_deg"] - truth["target_angle_deg"]) ** 2)) < 1.0
    sheet = sheets.load_participants(out / "participants.tsv", root=root)
    (rec,) = readers.read_participant(sheet.loc["T01"], root=root, max_gap_samples=10)
    noise = rec.angle_deg[::10] - truth["angle_deg"].to_numpy()
    assert abs(np.std(noise) - 0.3) < 0.05  # goniometer = replay + 0.3 deg noise


def test_generation_is_deterministic(cohort, tiny_cfg, tmp_path) -> None:
    _, out, _, _ = cohort
    again = tmp_path / "raw"
    write_cohort(tiny_cfg, again, repo_root=tmp_path)
    assert _files(out) == _files(again)
    for rel in _files(out):
        if rel.name == "participants.tsv":
            continue  # holds the trial paths, relative to a different root
        assert (
            hashlib.sha256((out / rel).read_bytes()).digest()
            == hashlib.sha256((again / rel).read_bytes()).digest()
        ), rel


def test_replay_check_inside_the_generator_fires(repo, tmp_path) -> None:
    cfg = _tiny(repo)
    cfg["cycles_per_trial"] = [1, 1]
    cfg["movement"]["cycle_duration_s"] = 0.5
    cfg["tracking"]["replay_tolerance_deg"] = 1e-9  # far below the collocation error
    with pytest.raises(ReplayError, match="T01 trial01 cycle 1: open-loop replay"):
        write_cohort(cfg, tmp_path / "raw", repo_root=tmp_path)


def test_config_errors_name_the_field(repo) -> None:
    cfg = _tiny(repo)
    cfg["tracking"]["weights"]["angle_per_deg2_s"] = -1.0
    with pytest.raises(TwinConfigError, match="field tracking.weights.angle_per_deg2_s"):
        validate_config(cfg, source="twin.yaml")
    cfg = _tiny(repo)
    cfg["true_mapping"]["shape_a"] = [-4.0, -1.0]
    with pytest.raises(TwinConfigError, match="true_mapping.shape_a"):
        validate_config(cfg)
    cfg = _tiny(repo)
    cfg["movement"]["pause_s"] = [0.1, 0.3]
    with pytest.raises(TwinConfigError, match="movement.pause_s"):
        validate_config(cfg)


def test_target_is_a_minimum_jerk_cycle() -> None:
    t = np.linspace(-0.2, 2.9, 3101)
    q = target_angle_deg(t, rest_deg=8.0, peak_deg=85.0, duration_s=2.7, peak_phase=0.5)
    assert q[0] == 8.0 and q[-1] == pytest.approx(8.0) and q.max() == pytest.approx(85.0)
    assert t[np.argmax(q)] == pytest.approx(1.35, abs=1e-3)
    dq = np.gradient(q, t)
    assert abs(dq[np.searchsorted(t, 0.0)]) < 1e-2 and abs(dq[np.searchsorted(t, 2.7)]) < 1e-1
