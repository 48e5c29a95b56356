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


def test_negative_control_generator_is_deterministic_and_writes_the_formats_of_the_cohort(
    repo, synth_config, tmp_path
) -> None:
    """The independent-draw generator (emgsim.synth.cohort; the negative control, no longer the study's
    data) regenerates byte for byte, and writes the same participants and raw files as the committed cohort
    (the digital twin, emgsim.synth.twin)."""
    digests = []
    for run in ("a", "b"):
        out = tmp_path / run / "data" / "raw"
        out.mkdir(parents=True)
        write_cohort(synth_config, out, repo_root=tmp_path / run)
        digests.append({p.relative_to(out): _digest(p) for p in sorted(out.rglob("*")) if p.is_file()})
    assert digests[0] == digests[1]
    committed = repo / "data" / "raw"
    raw_files = sorted(p.relative_to(committed) for p in committed.glob("P*/trial*"))
    assert raw_files == sorted(
        p for p in digests[0] if p.parent.name != "truth" and p.name.startswith("trial")
    )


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
    """Committed (twin) cohort: the triceps bursts around peak flexion (braking), the flexors are active
    during flexion well above their rest level, and every muscle's tonic rest drive is low."""
    truth = pd.read_csv(repo / "data" / "raw" / "P01" / "truth" / "trial01.csv.gz")
    cycles = pd.read_csv(repo / "data" / "raw" / "P01" / "truth" / "cycles.tsv", sep="\t")
    rest = truth[truth["time_s"] < 1.0]
    for m in MUSCLES:
        assert rest[f"drive_{m}"].max() < 0.15, m  # tonic: < 15 % of maximal drive
    for c in cycles[cycles["trial"] == "trial01"].itertuples():
        inside = truth[(truth["time_s"] >= c.start_s) & (truth["time_s"] <= c.end_s)]
        phase = ((inside["time_s"] - c.start_s) / (c.end_s - c.start_s)).to_numpy()
        assert 0.3 < phase[int(np.argmax(inside["drive_TRIlong"]))] < 0.7
        flexion = inside[phase < (c.peak_s - c.start_s) / (c.end_s - c.start_s)]
        assert flexion["drive_BIClong"].mean() > 2 * rest["drive_BIClong"].mean()


def test_angle_profile_rises_to_the_peak_and_returns() -> None:
    phase = np.linspace(0, 1, 1001)
    angle = angle_profile(phase, start_deg=10.0, excursion_deg=80.0, peak_phase=0.5)
    assert angle[0] == pytest.approx(10.0) and angle[-1] == pytest.approx(10.0)
    assert angle.max() == pytest.approx(90.0) and phase[np.argmax(angle)] == pytest.approx(0.5)
