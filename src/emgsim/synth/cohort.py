"""Synthetic cohort: seeded, physiologically shaped stand-in for the paper's (non-public) recordings.

Every participant performs 2–3 trials of self-paced cyclic elbow flexion–extension, seated and unloaded
(paper §2.2). Per cycle, a hidden *neural drive* in [0, 1] is defined for each muscle as a sum of smooth
bursts placed on the movement phase:

* flexors (BIClong, BRA, BRD): a concentric burst that starts just before movement onset and lifts the
  forearm, and a smaller eccentric burst that lowers it against gravity;
* triceps (TRIlong): a braking burst around peak flexion and a small burst at the start of extension;
* every muscle: a low tonic co-contraction level.

Timing, amplitude and cycle duration are participant-specific and vary from cycle to cycle. The recorded
surface EMG is ``gain * drive(t) * carrier(t)``, with the carrier a unit-variance band-limited Gaussian
process (the interference pattern of motor-unit action potentials), plus sensor noise, 50 Hz mains with a
harmonic, a DC offset, slow baseline drift, motion-artefact transients at the movement reversals, and a little
crosstalk between neighbouring muscles. The goniometer angle is a smooth flexion–extension trajectory
consistent with the drive timing, plus sensor noise.

The ground truth (drive of all four muscles including unrecorded ones, clean angle, cycle boundaries) is
written apart, to ``<participant>/truth/``; the pipeline never reads it, only the tests do.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
from scipy import signal

from emgsim import MUSCLES

#: Pairs (target, source, fraction): the target channel also picks up ``fraction`` of the source's EMG.
CROSSTALK_PAIRS: tuple[tuple[str, str], ...] = (
    ("BIClong", "BRA"),
    ("BRA", "BIClong"),
    ("BRD", "BIClong"),
    ("TRIlong", "BIClong"),
)


@dataclass(frozen=True)
class ParticipantSynthSpec:
    """What the cohort config says of one synthetic participant."""

    participant_id: str
    sex: str
    age_years: int
    n_trials: int
    file_format: str  # csv | tsv | delimited | c3d
    recorded: tuple[str, ...]  # muscles with an EMG channel
    emg_counts_per_mv: float  # 1.0: file in mV; 1000.0: integer counts of 1 µV
    angle_unit: str  # deg | rad
    angle_sign: int  # the goniometer's sign: file value = sign * flexion angle


@dataclass(frozen=True)
class SynthTrial:
    """One synthetic trial: the recorded signals and the hidden truth, both at the raw sampling rate."""

    time_s: np.ndarray
    emg_mv: dict[str, np.ndarray]  # recorded muscles only
    angle_deg: np.ndarray  # goniometer reading (flexion positive, noise included)
    drive: dict[str, np.ndarray]  # hidden neural drive of all model muscles
    angle_clean_deg: np.ndarray
    cycles: pd.DataFrame  # cycle, start_s, end_s, peak_s of the generator


def _bump(phase: np.ndarray, *, centre: float, width: float) -> np.ndarray:
    """Smooth compact burst: raised cosine of full width ``width`` centred at ``centre`` (phase units)."""
    z = (phase - centre) / width
    return np.where(np.abs(z) < 0.5, 0.5 * (1.0 + np.cos(2.0 * np.pi * z)), 0.0)


def angle_profile(
    phase: np.ndarray, *, start_deg: float, excursion_deg: float, peak_phase: float
) -> np.ndarray:
    """Flexion–extension trajectory over one cycle (phase 0–1): sine-squared rise to the peak, then return."""
    up = np.sin(0.5 * np.pi * np.clip(phase / peak_phase, 0.0, 1.0)) ** 2
    down = np.cos(0.5 * np.pi * np.clip((phase - peak_phase) / (1.0 - peak_phase), 0.0, 1.0)) ** 2
    return start_deg + excursion_deg * np.where(phase <= peak_phase, up, down)


def drive_profile(phase: np.ndarray, *, muscle: str, params: Mapping[str, float]) -> np.ndarray:
    """Hidden neural drive of ``muscle`` over one cycle (phase may extend slightly outside 0–1).

    ``params`` carries the participant's and cycle's amplitude and timing values (see :func:`_cycle_params`).
    """
    shift = params[f"{muscle}_shift"]
    amp = params[f"{muscle}_amp"]
    if muscle == "TRIlong":
        shape = _bump(phase, centre=params["peak_phase"] - 0.02 + shift, width=0.30) + 0.5 * _bump(
            phase, centre=params["peak_phase"] + 0.12 + shift, width=0.20
        )
    else:
        shape = _bump(phase, centre=0.16 + shift, width=0.42) + params["eccentric_ratio"] * _bump(
            phase, centre=params["peak_phase"] + 0.22 + shift, width=0.32
        )
    return amp * shape


def _carrier(
    rng: np.random.Generator, n: int, *, sampling_rate_hz: float, band_hz: tuple[float, float]
) -> np.ndarray:
    """Unit-variance band-limited Gaussian noise: the interference pattern of surface EMG."""
    sos = signal.butter(2, band_hz, btype="bandpass", fs=sampling_rate_hz, output="sos")
    x = signal.sosfilt(sos, rng.standard_normal(n + 2000))[2000:]
    return x / np.std(x)


def _cycle_params(rng: np.random.Generator, base: Mapping[str, float], cfg: Mapping) -> dict[str, float]:
    """Draw one cycle's amplitudes and timings around the participant's values."""
    var = cfg["cycle_variability"]
    out = dict(base)
    for m in MUSCLES:
        out[f"{m}_amp"] = base[f"{m}_amp"] * (1.0 + var["amplitude_cv"] * rng.standard_normal())
        out[f"{m}_shift"] = base[f"{m}_shift"] + var["timing_sd"] * rng.standard_normal()
    out["duration_s"] = base["duration_s"] * (1.0 + var["duration_cv"] * rng.standard_normal())
    out["excursion_deg"] = base["excursion_deg"] * (1.0 + var["excursion_cv"] * rng.standard_normal())
    out["peak_phase"] = base["peak_phase"] + var["timing_sd"] * rng.standard_normal()
    return out


def _participant_params(rng: np.random.Generator, cfg: Mapping) -> dict[str, float]:
    """Participant-specific drive amplitudes, timing shifts, cycle duration and movement excursion."""
    p = cfg["participant_variability"]
    d = cfg["drive"]
    out: dict[str, float] = {}
    for m in MUSCLES:
        out[f"{m}_amp"] = d["peak"][m] * float(np.exp(p["amplitude_log_sd"] * rng.standard_normal()))
        out[f"{m}_shift"] = p["timing_sd"] * rng.standard_normal()
        out[f"{m}_gain_mv"] = cfg["emg"]["gain_mv"][m] * float(
            np.exp(p["gain_log_sd"] * rng.standard_normal())
        )
    out["duration_s"] = cfg["movement"]["cycle_duration_s"] + p["duration_sd_s"] * rng.standard_normal()
    out["excursion_deg"] = cfg["movement"]["excursion_deg"] + p["excursion_sd_deg"] * rng.standard_normal()
    out["start_deg"] = cfg["movement"]["start_deg"] + p["start_sd_deg"] * rng.standard_normal()
    out["peak_phase"] = cfg["movement"]["peak_phase"]
    out["eccentric_ratio"] = d["eccentric_ratio"]
    out["tonic"] = d["tonic"]
    return out


def synth_trial(
    rng: np.random.Generator, *, base: Mapping[str, float], spec: ParticipantSynthSpec, cfg: Mapping
) -> SynthTrial:
    """Generate one trial: rest, ``n`` cycles separated by short pauses, rest."""
    fs = float(cfg["sampling_rate_hz"])
    mv = cfg["movement"]
    lo, hi = cfg["cycles_per_trial"]
    n_cycles = int(rng.integers(lo, hi + 1))
    cycles = [_cycle_params(rng, base, cfg) for _ in range(n_cycles)]
    pause_lo, pause_hi = (float(v) for v in mv["pause_s"])
    pauses = rng.uniform(pause_lo, pause_hi, size=n_cycles - 1)
    starts, t = [], float(mv["rest_s"])
    for k, c in enumerate(cycles):
        starts.append(t)
        t += c["duration_s"] + (pauses[k] if k < n_cycles - 1 else 0.0)
    total_s = t + float(mv["rest_s"])
    n = int(round(total_s * fs))
    time_s = np.arange(n) / fs

    angle = np.full(n, base["start_deg"])
    drive = {m: np.full(n, base["tonic"]) for m in MUSCLES}
    rows = []
    for k, (c, t0) in enumerate(zip(cycles, starts, strict=True)):
        phase = (time_s - t0) / c["duration_s"]
        inside = (phase >= 0.0) & (phase <= 1.0)
        angle[inside] = angle_profile(
            phase[inside],
            start_deg=base["start_deg"],
            excursion_deg=c["excursion_deg"],
            peak_phase=c["peak_phase"],
        )
        # bursts may begin slightly before movement onset (electromechanical delay), so evaluate them widely
        near = (phase >= -0.3) & (phase <= 1.3)
        for m in MUSCLES:
            drive[m][near] += drive_profile(phase[near], muscle=m, params=c)
        rows.append((k + 1, t0, t0 + c["duration_s"], t0 + c["peak_phase"] * c["duration_s"]))
    drive = {m: np.clip(x, 0.0, 1.0) for m, x in drive.items()}

    emg = recorded_emg(
        rng,
        time_s=time_s,
        drive=drive,
        gains_mv={m: base[f"{m}_gain_mv"] for m in MUSCLES},
        recorded=spec.recorded,
        reversals_s=[r[3] for r in rows] + [r[2] for r in rows],
        cfg=cfg,
    )
    goniometer = angle + cfg["goniometer"]["noise_deg"] * rng.standard_normal(n)
    cyc = pd.DataFrame(rows, columns=["cycle", "start_s", "end_s", "peak_s"])
    return SynthTrial(
        time_s=time_s, emg_mv=emg, angle_deg=goniometer, drive=drive, angle_clean_deg=angle, cycles=cyc
    )


def recorded_emg(
    rng: np.random.Generator,
    *,
    time_s: np.ndarray,
    drive: Mapping[str, np.ndarray],
    gains_mv: Mapping[str, float],
    recorded: Sequence[str],
    reversals_s: Sequence[float],
    cfg: Mapping,
) -> dict[str, np.ndarray]:
    """The surface EMG (mV) of the recorded muscles from the neural drive of every muscle.

    Each muscle's source is ``gain * drive * carrier`` (a unit-variance band-limited Gaussian interference
    pattern); a recorded channel adds ``cfg['emg']['crosstalk']`` of its neighbours' sources
    (:data:`CROSSTALK_PAIRS`) and the contamination (noise, offset, drift, mains, artefacts at the movement
    reversals). Draws from ``rng`` in a fixed order: every carrier, then each recorded channel's
    contamination.
    """
    emg_cfg = cfg["emg"]
    fs = float(cfg["sampling_rate_hz"])
    n = len(time_s)
    band_hz = tuple(emg_cfg["carrier_band_hz"])
    sources = {
        m: gains_mv[m] * drive[m] * _carrier(rng, n, sampling_rate_hz=fs, band_hz=band_hz) for m in MUSCLES
    }
    emg = {}
    for m in recorded:
        x = sources[m].copy()
        for target, source in CROSSTALK_PAIRS:
            if target == m:
                x += emg_cfg["crosstalk"] * sources[source]
        x += _contamination(rng, time_s, reversals_s=list(reversals_s), cfg=emg_cfg)
        emg[m] = x
    return emg


def _contamination(
    rng: np.random.Generator, time_s: np.ndarray, *, reversals_s: list[float], cfg: Mapping
) -> np.ndarray:
    """Sensor noise, DC offset, baseline drift, 50 Hz mains (+ 3rd harmonic), motion-artefact transients."""
    n = len(time_s)
    noise = cfg["noise_mv"] * rng.standard_normal(n)
    offset = cfg["offset_mv"] * rng.standard_normal()
    drift_f = rng.uniform(*cfg["drift_hz"])
    drift = cfg["drift_mv"] * np.sin(2 * np.pi * drift_f * time_s + rng.uniform(0, 2 * np.pi))
    mains_phase = rng.uniform(0, 2 * np.pi)
    mains = cfg["mains_mv"] * (
        np.sin(2 * np.pi * cfg["mains_hz"] * time_s + mains_phase)
        + 0.3 * np.sin(2 * np.pi * 3 * cfg["mains_hz"] * time_s + 3 * mains_phase)
    )
    artefacts = np.zeros(n)
    for t0 in reversals_s:
        if rng.uniform() < cfg["artefact_probability"]:
            f = rng.uniform(*cfg["artefact_hz"])
            dt = time_s - t0
            win = (dt >= 0) & (dt < 0.4)
            artefacts[win] += (
                cfg["artefact_mv"]
                * rng.uniform(0.5, 1.0)
                * np.sin(2 * np.pi * f * dt[win])
                * np.exp(-dt[win] / 0.08)
            )
    return noise + offset + drift + mains + artefacts


#: Channel labels written to the synthetic files (Delsys-like sensor names), by model muscle.
CHANNEL_LABELS: dict[str, str] = {
    "BIClong": "Biceps_EMG",
    "TRIlong": "Triceps_EMG",
    "BRA": "Brachialis_EMG",
    "BRD": "Brachioradialis_EMG",
}
ANGLE_LABEL = "Goniometer"
TRUTH_DECIMATION = 10  # truth files hold every 10th raw sample (200 Hz at 2000 Hz): the drive is < 5 Hz


def participant_specs(cfg: Mapping) -> list[ParticipantSynthSpec]:
    """The cohort's participants as typed specs (from ``config/synth.yaml``)."""
    specs = []
    for p in cfg["participants"]:
        recorded = tuple(m for m in MUSCLES if m not in p.get("absent", []))
        specs.append(
            ParticipantSynthSpec(
                participant_id=p["id"],
                sex=p["sex"],
                age_years=int(p["age_years"]),
                n_trials=int(p["n_trials"]),
                file_format=p["format"],
                recorded=recorded,
                emg_counts_per_mv=float(p.get("emg_counts_per_mv", 1.0)),
                angle_unit=p.get("angle_unit", "deg"),
                angle_sign=int(p.get("angle_sign", 1)),
            )
        )
    return specs


def _columns(spec: ParticipantSynthSpec) -> list[str]:
    return ["time_s"] + [CHANNEL_LABELS[m] for m in spec.recorded] + [ANGLE_LABEL]


def _file_values(trial: SynthTrial, spec: ParticipantSynthSpec) -> np.ndarray:
    angle = spec.angle_sign * trial.angle_deg
    if spec.angle_unit == "rad":
        angle = np.deg2rad(angle)
    emg = [trial.emg_mv[m] * spec.emg_counts_per_mv for m in spec.recorded]
    if spec.emg_counts_per_mv != 1.0:
        emg = [np.round(x) for x in emg]
    return np.column_stack([trial.time_s, *emg, angle])


def _formats(spec: ParticipantSynthSpec) -> list[str]:
    emg_fmt = "%.0f" if spec.emg_counts_per_mv != 1.0 else "%.4f"
    angle_fmt = "%.5f" if spec.angle_unit == "rad" else "%.2f"
    return ["%.4f"] + [emg_fmt] * len(spec.recorded) + [angle_fmt]


def write_trial_file(
    path: Path,
    trial: SynthTrial,
    spec: ParticipantSynthSpec,
    *,
    sampling_rate_hz: float,
    dropouts: list[tuple[int, int]],
) -> None:
    """Write one trial in the participant's file format.

    ``dropouts`` are (first sample, length) runs of the EMG channels left empty, as a wireless sensor drops
    packets; the readers must count and interpolate them. C3D files carry no dropouts (the format has no
    empty value).
    """
    values = _file_values(trial, spec)
    cols = _columns(spec)
    if spec.file_format == "c3d":
        from emgsim.emg.readers import write_c3d

        write_c3d(
            path,
            sampling_rate_hz=sampling_rate_hz,
            analogs={c: values[:, j] for j, c in enumerate(cols) if c != "time_s"},
            units={c: ("deg" if c == ANGLE_LABEL else "mV") for c in cols if c != "time_s"},
        )
        return
    delimiter = {"csv": ",", "tsv": "\t", "delimited": ";"}[spec.file_format]
    formats = _formats(spec)
    text_cols = [np.char.mod(f, values[:, j]) for j, f in enumerate(formats)]
    for start, length in dropouts:
        for j in range(1, 1 + len(spec.recorded)):
            text_cols[j][start : start + length] = ""
    lines = [delimiter.join(row) for row in zip(*text_cols, strict=True)]
    newline = "\r\n" if spec.file_format == "delimited" else "\n"
    header = [] if spec.file_format == "delimited" else [delimiter.join(cols)]
    path.write_bytes((newline.join(header + lines) + newline).encode("ascii"))


def sheet_row(
    spec: ParticipantSynthSpec, trial_paths: list[str], *, sampling_rate_hz: float
) -> dict[str, str]:
    """The ``config/participants.tsv`` row that describes this synthetic participant's files."""
    fmt = spec.file_format
    return {
        "participant_id": spec.participant_id,
        "sex": spec.sex,
        "age_years": str(spec.age_years),
        "trials": ";".join(trial_paths),
        "format": fmt,
        "delimiter": ";" if fmt == "delimited" else "",
        "columns": ",".join(_columns(spec)) if fmt == "delimited" else "",
        "sampling_rate_hz": f"{sampling_rate_hz:g}",
        "channels": ";".join(f"{m}={CHANNEL_LABELS[m]}" for m in spec.recorded),
        "emg_scale_to_mv": f"{1.0 / spec.emg_counts_per_mv:g}",
        "angle_channel": ANGLE_LABEL,
        "angle_unit": spec.angle_unit,
        "angle_sign": str(spec.angle_sign),
        "segmentation": "angle",
    }


def write_cohort(cfg: Mapping, out_dir: Path, *, repo_root: Path) -> pd.DataFrame:
    """Generate the whole synthetic cohort into ``out_dir`` (seeded, byte-reproducible).

    Writes ``<id>/trialNN.<ext>`` and ``<id>/truth/`` per participant and returns the participants sheet
    (also written to ``out_dir/participants.tsv``) with trial paths relative to ``repo_root``.
    """
    fs = float(cfg["sampling_rate_hz"])
    rows = []
    for index, spec in enumerate(participant_specs(cfg)):
        rng = np.random.default_rng([int(cfg["seed"]), index])
        base = _participant_params(rng, cfg)
        pdir = out_dir / spec.participant_id
        (pdir / "truth").mkdir(parents=True, exist_ok=True)
        ext = {"csv": "csv", "tsv": "tsv", "delimited": "txt", "c3d": "c3d"}[spec.file_format]
        trial_paths, truth_cycles = [], []
        for k in range(spec.n_trials):
            name = f"trial{k + 1:02d}"
            trial = synth_trial(rng, base=base, spec=spec, cfg=cfg)
            dropouts = _dropouts(rng, len(trial.time_s), cfg) if spec.file_format != "c3d" else []
            path = pdir / f"{name}.{ext}"
            write_trial_file(path, trial, spec, sampling_rate_hz=fs, dropouts=dropouts)
            trial_paths.append(path.resolve().relative_to(repo_root.resolve()).as_posix())
            _write_truth(pdir / "truth" / f"{name}.csv", trial)
            cyc = trial.cycles.copy()
            cyc.insert(0, "trial", name)
            cyc["dropout_samples"] = sum(length for _, length in dropouts)
            truth_cycles.append(cyc)
        pd.concat(truth_cycles).to_csv(
            pdir / "truth" / "cycles.tsv", sep="\t", index=False, float_format="%.4f"
        )
        rows.append(sheet_row(spec, trial_paths, sampling_rate_hz=fs))
    sheet = pd.DataFrame(rows)
    sheet.to_csv(out_dir / "participants.tsv", sep="\t", index=False)
    return sheet


def _dropouts(rng: np.random.Generator, n: int, cfg: Mapping) -> list[tuple[int, int]]:
    d = cfg["dropouts"]
    count = int(rng.integers(0, d["max_per_trial"] + 1))
    starts = np.sort(rng.integers(1000, n - 1000, size=count))
    return [(int(s), int(rng.integers(1, d["max_length_samples"] + 1))) for s in starts]


def _write_truth(path: Path, trial: SynthTrial) -> None:
    sl = slice(None, None, TRUTH_DECIMATION)
    table = pd.DataFrame(
        {
            "time_s": trial.time_s[sl],
            **{f"drive_{m}": trial.drive[m][sl] for m in MUSCLES},
            "angle_deg": trial.angle_clean_deg[sl],
        }
    )
    table.to_csv(path, index=False, float_format="%.6f")
