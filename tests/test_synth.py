"""The committed synthetic cohort: reproducible from its seed, shaped like the paper's cohort (§2.2)."""

from __future__ import annotations

import hashlib

import numpy as np
import pandas as pd
import pytest

from emgsim import MUSCLES
from emgsim.synth.cohort import angle_profile, write_cohort


def _digest(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def test_regenerating_the_cohort_gives_byte_identical_files(repo, synth_config, tmp_path) -> None:
    out = tmp_path / "data" / "raw"
    out.mkdir(parents=True)
    write_cohort(synth_config, out, repo_root=tmp_path)
    committed = repo / "data" / "raw"
    generated = sorted(p.relative_to(out) for p in out.rglob("*") if p.is_file())
    expected = sorted(
        p.relative_to(committed) for p in committed.rglob("*") if p.is_file() and p.name != "README.md"
    )
    assert generated == expected
    for rel in generated:
        assert _digest(out / rel) == _digest(committed / rel), rel


def test_cohort_matches_the_paper_description(repo) -> None:
    sheet = pd.read_csv(repo / "data" / "raw" / "participants.tsv", sep="\t", dtype=str)
    assert len(sheet) == 5
    assert sorted(sheet["sex"]) == ["F", "F", "M", "M", "M"]  # 3 males, 2 females
    ages = sheet["age_years"].astype(int)
    assert ages.mean() == pytest.approx(22, abs=0.5) and ages.std() <= 1.0  # 22 +- 1 years
    assert (sheet["sampling_rate_hz"] == "2000").all()  # Delsys at 2000 Hz
    for pid in sheet["participant_id"]:
        cycles = pd.read_csv(repo / "data" / "raw" / pid / "truth" / "cycles.tsv", sep="\t")
        per_trial = cycles.groupby("trial").size()
        assert 2 <= len(per_trial) <= 3 and (per_trial >= 8).all()
        durations = cycles["end_s"] - cycles["start_s"]
        assert durations.between(2.2, 3.3).all() and durations.std() > 0  # self-paced, variable


def test_cohort_stays_small(repo) -> None:
    size = sum(p.stat().st_size for p in (repo / "data" / "raw").rglob("*") if p.is_file())
    assert size < 30e6


def test_hidden_drive_is_physiologically_shaped(repo) -> None:
    """Flexors burst during flexion, triceps around peak flexion (braking), low tonic level at rest."""
    truth = pd.read_csv(repo / "data" / "raw" / "P01" / "truth" / "trial01.csv")
    cycles = pd.read_csv(repo / "data" / "raw" / "P01" / "truth" / "cycles.tsv", sep="\t")
    c = cycles[cycles["trial"] == "trial01"].iloc[0]
    inside = truth[(truth["time_s"] >= c["start_s"]) & (truth["time_s"] <= c["end_s"])]
    phase = (inside["time_s"] - c["start_s"]) / (c["end_s"] - c["start_s"])
    assert 0.0 <= phase.iloc[int(np.argmax(inside["drive_BIClong"]))] < 0.35
    assert 0.3 < phase.iloc[int(np.argmax(inside["drive_TRIlong"]))] < 0.7
    rest = truth[truth["time_s"] < 1.0]
    for m in MUSCLES:
        assert rest[f"drive_{m}"].max() < 0.06


def test_angle_profile_rises_to_the_peak_and_returns() -> None:
    phase = np.linspace(0, 1, 1001)
    angle = angle_profile(phase, start_deg=10.0, excursion_deg=80.0, peak_phase=0.5)
    assert angle[0] == pytest.approx(10.0) and angle[-1] == pytest.approx(10.0)
    assert angle.max() == pytest.approx(90.0) and phase[np.argmax(angle)] == pytest.approx(0.5)
