"""EMG preprocessing (paper §2.2): from raw surface EMG to normalised activation envelopes per movement cycle.

The chain, each step a small pure function:

1. DC-offset removal (:func:`remove_offset`)
2. band-pass 20–450 Hz, Butterworth, zero-lag (:func:`band_pass`)
3. full-wave rectification
4. low-pass 5 Hz, Butterworth, zero-lag: the linear envelope (:func:`low_pass`)
5. normalisation of each muscle to its maximum across all trials of the participant (:func:`normalisers`)
6. cycle segmentation from the elbow angle (:func:`segment_cycles_from_angle`) or from the flexor EMG
   (:func:`segment_cycles_from_emg`); every cycle outside the plausible duration and regularity bounds is
   flagged (:func:`flag_implausible_cycles`), never dropped or used silently
7. time normalisation to 0–100 % and resampling to the simulation time step (:func:`resample_cycle`).

Zero-lag filtering is a forward–backward pass of second-order sections (:func:`scipy.signal.sosfiltfilt`). A
forward–backward pass squares the magnitude response, so a design cut-off of ``f`` gives -6 dB (not -3 dB) at
``f``. :class:`FilterSpec` says which one the configured cut-off means: ``per_pass`` (the cut-off of the
designed filter, as MATLAB's ``butter`` + ``filtfilt`` gives) or ``effective`` (the -3 dB point of the
zero-lag response; the design cut-off is moved outward to get it).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, fields
from typing import Any, Literal

import numpy as np
import pandas as pd

from emgsim import FLEXORS
from emgsim.errors import PreprocessingError

CutoffConvention = Literal["per_pass", "effective"]

#: Largest |EMG| (mV) preprocessing accepts: a backstop for callers that read without the reader's
#: plausibility limit (config ``io.emg_plausible_max_mv``, 20 mV). Squares of larger values (RMS, power
#: spectra of the screening) approach float64 overflow long before 1e154; 1e6 mV = 1 kV is no electrode's.
MAX_EMG_MAGNITUDE_MV = 1.0e6


@dataclass(frozen=True)
class FilterSpec:
    """Parameters of the EMG filters (paper §2.2).

    Attributes:
        bandpass_low_hz: lower band-pass cut-off (Hz).
        bandpass_high_hz: upper band-pass cut-off (Hz).
        bandpass_order: Butterworth design order ``N`` of :func:`scipy.signal.butter` (per band edge).
        envelope_cutoff_hz: low-pass cut-off of the linear envelope (Hz).
        envelope_order: Butterworth design order of the envelope low-pass.
        cutoff_convention: ``per_pass`` or ``effective`` (see the module docstring).
    """

    bandpass_low_hz: float
    bandpass_high_hz: float
    bandpass_order: int
    envelope_cutoff_hz: float
    envelope_order: int
    cutoff_convention: CutoffConvention

    @classmethod
    def from_config(cls, block: Mapping[str, Any]) -> FilterSpec:
        """From the complete ``preprocess`` block (:func:`emgsim.config.config_block`)."""
        return cls(
            bandpass_low_hz=float(block["bandpass_low_hz"]),
            bandpass_high_hz=float(block["bandpass_high_hz"]),
            bandpass_order=int(block["bandpass_order"]),
            envelope_cutoff_hz=float(block["envelope_cutoff_hz"]),
            envelope_order=int(block["envelope_order"]),
            cutoff_convention=block["cutoff_convention"],
        )


def _zero_lag_factor(order: int) -> float:
    """Normalised-frequency factor ``k`` at which a Butterworth prototype has power gain ``2**-0.5``.

    A forward–backward pass squares the power response, so the zero-lag response is -3 dB where the single
    pass is -1.5 dB: ``1 / (1 + k**(2N)) = 2**-0.5`` gives ``k = (sqrt(2) - 1) ** (1 / (2N))``.
    """
    return float((np.sqrt(2.0) - 1.0) ** (1.0 / (2 * order)))


def _warp(f_hz: float, fs_hz: float) -> float:
    return float(np.tan(np.pi * f_hz / fs_hz))


def _unwarp(w: float, fs_hz: float) -> float:
    return float(np.arctan(w) * fs_hz / np.pi)


def _design_lowpass_hz(cutoff_hz: float, *, order: int, sampling_rate_hz: float, convention: str) -> float:
    """Design cut-off of a low-pass whose cut-off means ``convention`` (bilinear-warped frequencies)."""
    _check_convention(convention)
    if convention == "per_pass":
        return cutoff_hz
    return _unwarp(_warp(cutoff_hz, sampling_rate_hz) / _zero_lag_factor(order), sampling_rate_hz)


def _design_band_hz(
    low_hz: float, high_hz: float, *, order: int, sampling_rate_hz: float, convention: str
) -> tuple[float, float]:
    """Design edges of a band-pass whose edges mean ``convention``.

    The low-pass-to-band-pass transform maps the prototype frequency ``k`` to the edges; keeping the centre
    ``w0**2 = wl * wh`` and widening the bandwidth by ``1/k`` puts the zero-lag -3 dB points on the targets.
    """
    _check_convention(convention)
    if convention == "per_pass":
        return low_hz, high_hz
    wl, wh = _warp(low_hz, sampling_rate_hz), _warp(high_hz, sampling_rate_hz)
    bandwidth = (wh - wl) / _zero_lag_factor(order)
    centre_sq = wl * wh
    wl_design = (-bandwidth + np.sqrt(bandwidth**2 + 4 * centre_sq)) / 2
    return _unwarp(wl_design, sampling_rate_hz), _unwarp(wl_design + bandwidth, sampling_rate_hz)


def _check_convention(convention: str) -> None:
    if convention not in ("per_pass", "effective"):
        raise PreprocessingError(f"cutoff_convention must be 'per_pass' or 'effective', got {convention!r}")


def remove_offset(x: np.ndarray) -> np.ndarray:
    """Remove the DC offset (the mean) of a signal.

    >>> remove_offset(np.array([1.0, 2.0, 3.0])).tolist()
    [-1.0, 0.0, 1.0]
    """
    return x - np.mean(x)


def bandpass_sos(*, sampling_rate_hz: float, spec: FilterSpec) -> np.ndarray:
    """Second-order sections of the EMG band-pass.

    Raises:
        PreprocessingError: the sampling rate is too low for the upper cut-off (Nyquist <= cut-off).
    """
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    nyquist = sampling_rate_hz / 2.0
    if nyquist <= spec.bandpass_high_hz:
        raise PreprocessingError(
            f"sampling rate {sampling_rate_hz:g} Hz is too low for a {spec.bandpass_high_hz:g} Hz band-pass: "
            f"the Nyquist frequency ({nyquist:g} Hz) must exceed the upper cut-off"
        )
    if not 0 < spec.bandpass_low_hz < spec.bandpass_high_hz:
        raise PreprocessingError(
            f"band-pass cut-offs must satisfy 0 < low < high, "
            f"got {spec.bandpass_low_hz}, {spec.bandpass_high_hz}"
        )
    low, high = _design_band_hz(
        spec.bandpass_low_hz,
        spec.bandpass_high_hz,
        order=spec.bandpass_order,
        sampling_rate_hz=sampling_rate_hz,
        convention=spec.cutoff_convention,
    )
    return signal.butter(
        spec.bandpass_order, [low, high], btype="bandpass", fs=sampling_rate_hz, output="sos"
    )


def lowpass_sos(
    *, sampling_rate_hz: float, cutoff_hz: float, order: int, convention: CutoffConvention = "per_pass"
) -> np.ndarray:
    """Second-order sections of a Butterworth low-pass (the envelope filter)."""
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    if not 0 < cutoff_hz < sampling_rate_hz / 2.0:
        raise PreprocessingError(
            f"low-pass cut-off {cutoff_hz:g} Hz must lie between 0 and the Nyquist frequency "
            f"{sampling_rate_hz / 2:g} Hz"
        )
    design = _design_lowpass_hz(
        cutoff_hz, order=order, sampling_rate_hz=sampling_rate_hz, convention=convention
    )
    return signal.butter(order, design, btype="lowpass", fs=sampling_rate_hz, output="sos")


def band_pass(x: np.ndarray, *, sampling_rate_hz: float, spec: FilterSpec) -> np.ndarray:
    """Zero-lag band-pass of raw EMG (forward–backward second-order sections)."""
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    return signal.sosfiltfilt(bandpass_sos(sampling_rate_hz=sampling_rate_hz, spec=spec), x)


def low_pass(
    x: np.ndarray,
    *,
    sampling_rate_hz: float,
    cutoff_hz: float,
    order: int,
    convention: CutoffConvention = "per_pass",
) -> np.ndarray:
    """Zero-lag Butterworth low-pass (forward–backward second-order sections)."""
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    sos = lowpass_sos(
        sampling_rate_hz=sampling_rate_hz, cutoff_hz=cutoff_hz, order=order, convention=convention
    )
    return signal.sosfiltfilt(sos, x)


def linear_envelope(emg_mv: np.ndarray, *, sampling_rate_hz: float, spec: FilterSpec) -> np.ndarray:
    """Linear envelope of raw EMG: offset removal, band-pass, full-wave rectification, low-pass (§2.2).

    Returns the envelope in the unit of the input (mV). A zero-lag low-pass of a rectified signal can
    undershoot zero by a tiny amount next to a steep burst; such values are kept here
    (:func:`preprocess_participant` counts them, with the lowest value, and clips the normalised envelope to
    [0, 1]).
    """
    filtered = band_pass(
        remove_offset(np.asarray(emg_mv, dtype=float)), sampling_rate_hz=sampling_rate_hz, spec=spec
    )
    return low_pass(
        np.abs(filtered),
        sampling_rate_hz=sampling_rate_hz,
        cutoff_hz=spec.envelope_cutoff_hz,
        order=spec.envelope_order,
        convention=spec.cutoff_convention,
    )


def normalisers(envelopes: Sequence[Mapping[str, np.ndarray]]) -> dict[str, float]:
    """Per-muscle normaliser: the maximum envelope value across all trials of one participant (§2.2).

    Args:
        envelopes: one mapping muscle -> envelope per trial.

    Raises:
        PreprocessingError: a muscle's maximum is not positive (a flat or dead channel cannot be normalised).
    """
    muscles = sorted({m for env in envelopes for m in env})
    result: dict[str, float] = {}
    for m in muscles:
        peak = max(float(np.max(env[m])) for env in envelopes if m in env)
        if not np.isfinite(peak) or peak <= 0:
            raise PreprocessingError(
                f"muscle {m}: the envelope maximum is {peak!r}; a flat channel cannot be normalised"
            )
        result[m] = peak
    return result


def normalise(envelope: np.ndarray, normaliser: float) -> np.ndarray:
    """Divide an envelope by its normaliser, so that the participant-wide maximum is exactly 1."""
    return np.asarray(envelope, dtype=float) / normaliser


@dataclass(frozen=True)
class SegmentationSpec:
    """Parameters of the cycle segmentation and of the plausibility check of the segmented cycles.

    Attributes:
        angle_lowpass_hz: zero-lag low-pass applied to the angle before detection (Hz).
        min_excursion_deg: a flexion peak must rise at least this much above the surrounding troughs (deg).
        onset_threshold_deg: movement onset/completion is where the angle is this far above the trough (deg).
        min_cycle_s: shortest plausible cycle; peaks closer than this are one movement (s).
        emg_threshold: for EMG segmentation, the burst threshold as a fraction of the flexor envelope's range.
        cycle_duration_s: ``(shortest, longest)`` plausible cycle duration (s); a cycle outside is flagged
            (:func:`flag_implausible_cycles`).
        max_cycle_deviation: a cycle whose duration deviates from the trial's median (of the cycles within
            ``cycle_duration_s``) by more than this share of that median is flagged as irregular (-).
    """

    angle_lowpass_hz: float
    min_excursion_deg: float
    onset_threshold_deg: float
    min_cycle_s: float
    emg_threshold: float
    cycle_duration_s: tuple[float, float]
    max_cycle_deviation: float

    def __post_init__(self) -> None:
        lo, hi = self.cycle_duration_s
        if not 0 < lo < hi:
            raise PreprocessingError(
                f"segmentation.cycle_duration_s: expected [shortest, longest] with 0 < shortest < longest, "
                f"got {list(self.cycle_duration_s)}"
            )
        if not self.max_cycle_deviation > 0:
            raise PreprocessingError(
                f"segmentation.max_cycle_deviation: expected a positive value, got {self.max_cycle_deviation}"
            )

    @classmethod
    def from_config(cls, block: Mapping[str, Any]) -> SegmentationSpec:
        """From the complete ``segmentation`` block (:func:`emgsim.config.config_block`)."""
        values: dict[str, Any] = {}
        for f in fields(cls):
            v = block[f.name]
            values[f.name] = tuple(float(x) for x in v) if isinstance(v, list | tuple) else float(v)
        return cls(**values)


#: Columns :func:`flag_implausible_cycles` adds to a cycle table (and so to ``cycles.tsv``).
PLAUSIBILITY_COLUMNS: tuple[str, ...] = ("plausible", "implausible_reason")


def flag_implausible_cycles(cycles: pd.DataFrame, *, spec: SegmentationSpec) -> pd.DataFrame:
    """The cycle table of one trial with a plausibility flag and its reason per cycle.

    A cycle is implausible when its duration lies outside ``spec.cycle_duration_s`` or deviates from the
    trial's median duration by more than ``spec.max_cycle_deviation`` of it. The median is over the cycles
    within the duration range (so that a run of absurd "cycles" does not move it); with none there, only the
    duration bound applies. Nothing is dropped: the caller decides what an implausible cycle may be used for.

    Returns:
        A copy of ``cycles`` with ``plausible`` (bool) and ``implausible_reason`` (empty when plausible,
        otherwise every bound it breaks, ``"; "``-separated).

    Example:
        >>> spec = SegmentationSpec(6.0, 20.0, 1.0, 1.0, 0.3, cycle_duration_s=(1.0, 6.0),
        ...                         max_cycle_deviation=0.35)
        >>> t = pd.DataFrame({"cycle": [1, 2, 3, 4], "duration_s": [2.5, 2.6, 12.0, 3.9]})
        >>> flag_implausible_cycles(t, spec=spec)["plausible"].tolist()
        [True, True, False, False]
    """
    lo, hi = spec.cycle_duration_s
    out = cycles.copy()
    d = out["duration_s"].to_numpy(dtype=float)
    in_range = (d >= lo) & (d <= hi)
    median = float(np.median(d[in_range])) if in_range.any() else float("nan")
    reasons = []
    for k in range(d.size):
        why = []
        if not in_range[k]:
            why.append(f"duration {d[k]:.3g} s outside [{lo:g}, {hi:g}] s")
        if np.isfinite(median):
            deviation = abs(d[k] - median) / median
            if deviation > spec.max_cycle_deviation:
                why.append(
                    f"duration {d[k]:.3g} s deviates {100 * deviation:.0f} % from the trial median "
                    f"{median:.3g} s (max {100 * spec.max_cycle_deviation:g} %)"
                )
        reasons.append("; ".join(why))
    out["plausible"] = np.array([not r for r in reasons], dtype=bool)
    out["implausible_reason"] = reasons
    return out


def segment_cycles_from_angle(
    angle_deg: np.ndarray, *, sampling_rate_hz: float, spec: SegmentationSpec
) -> pd.DataFrame:
    """Movement cycles from the elbow angle: onset to completion of one flexion–extension cycle (§2.5).

    Each flexion peak with a prominence of at least ``min_excursion_deg`` is one cycle. Its onset is the last
    sample before the peak at which the (low-passed) angle is within ``onset_threshold_deg`` of the preceding
    trough; its completion is the first sample after the peak within that distance of the following trough.

    Returns:
        A table with ``cycle`` (1-based), ``start_sample``, ``end_sample`` (inclusive), ``peak_sample``,
        ``start_s``, ``end_s``, ``duration_s``.
    """
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    smooth = low_pass(
        np.asarray(angle_deg, dtype=float),
        sampling_rate_hz=sampling_rate_hz,
        cutoff_hz=spec.angle_lowpass_hz,
        order=2,
    )
    distance = max(1, int(spec.min_cycle_s * sampling_rate_hz / 2))
    peaks, _ = signal.find_peaks(smooth, prominence=spec.min_excursion_deg, distance=distance)
    rows = []
    for k, p in enumerate(peaks):
        left_lo = peaks[k - 1] if k > 0 else 0
        right_hi = peaks[k + 1] if k + 1 < len(peaks) else len(smooth) - 1
        left_trough = left_lo + int(np.argmin(smooth[left_lo : p + 1]))
        right_trough = p + int(np.argmin(smooth[p : right_hi + 1]))
        before = np.flatnonzero(smooth[left_trough : p + 1] <= smooth[left_trough] + spec.onset_threshold_deg)
        after = np.flatnonzero(
            smooth[p : right_trough + 1] <= smooth[right_trough] + spec.onset_threshold_deg
        )
        start = left_trough + int(before[-1])
        end = p + int(after[0])
        rows.append((k + 1, start, end, int(p)))
    return _cycle_table(rows, sampling_rate_hz)


def segment_cycles_from_emg(
    flexor_envelope: np.ndarray, *, sampling_rate_hz: float, spec: SegmentationSpec
) -> pd.DataFrame:
    """Movement cycles from the summed flexor envelope, for participants without a goniometer.

    A cycle starts where the envelope rises through ``emg_threshold`` of its range and ends where the next
    cycle starts; the last cycle ends where the envelope falls back below the threshold for the last time plus
    the median gap between a burst's end and the next burst's start. Cycle boundaries from EMG are therefore
    approximate (they include the pause between movements); prefer the angle where one was recorded.
    """
    env = np.asarray(flexor_envelope, dtype=float)
    lo, hi = np.percentile(env, 1), np.max(env)
    above = env > lo + spec.emg_threshold * (hi - lo)
    rises = np.flatnonzero(~above[:-1] & above[1:]) + 1
    falls = np.flatnonzero(above[:-1] & ~above[1:]) + 1
    min_gap = int(spec.min_cycle_s * sampling_rate_hz)
    onsets: list[int] = []
    for r in rises:
        if not onsets or r - onsets[-1] >= min_gap:
            onsets.append(int(r))
    if not onsets:
        return _cycle_table([], sampling_rate_hz)
    burst_ends = [int(falls[falls > o][0]) if np.any(falls > o) else len(env) - 1 for o in onsets]
    gaps = [onsets[k + 1] - burst_ends[k] for k in range(len(onsets) - 1)]
    tail = int(np.median(gaps)) if gaps else 0
    rows = []
    for k, o in enumerate(onsets):
        end = onsets[k + 1] - 1 if k + 1 < len(onsets) else min(len(env) - 1, burst_ends[k] + tail)
        peak = o + int(np.argmax(env[o : end + 1]))
        rows.append((k + 1, o, end, peak))
    return _cycle_table(rows, sampling_rate_hz)


def _cycle_table(rows: list[tuple[int, int, int, int]], sampling_rate_hz: float) -> pd.DataFrame:
    table = pd.DataFrame(rows, columns=["cycle", "start_sample", "end_sample", "peak_sample"], dtype="int64")
    table["start_s"] = table["start_sample"] / sampling_rate_hz
    table["end_s"] = table["end_sample"] / sampling_rate_hz
    table["duration_s"] = table["end_s"] - table["start_s"]
    return table


def resample_cycle(
    values: Mapping[str, np.ndarray],
    *,
    start_sample: int,
    end_sample: int,
    sampling_rate_hz: float,
    dt_s: float,
) -> pd.DataFrame:
    """Cut one cycle out of whole-trial signals and resample it onto the simulation time grid.

    The grid is ``time_s = 0, dt_s, 2 dt_s, ...`` up to the cycle's duration (from onset), with
    ``phase_pct = 100 * time_s / duration`` (time normalisation to 0–100 % of the cycle). Envelopes are
    band-limited to a few Hz, so linear interpolation from the raw sampling rate loses nothing of note.
    """
    if end_sample <= start_sample:
        raise PreprocessingError(f"cycle end sample {end_sample} must follow its start sample {start_sample}")
    duration_s = (end_sample - start_sample) / sampling_rate_hz
    n = int(np.floor(duration_s / dt_s + 1e-9)) + 1
    time_s = np.arange(n) * dt_s
    raw_t = np.arange(end_sample - start_sample + 1) / sampling_rate_hz
    # the minimum only absorbs floating-point rounding of the last grid point (phase 100 %)
    out = {"time_s": time_s, "phase_pct": np.minimum(100.0 * time_s / duration_s, 100.0)}
    for name, x in values.items():
        out[name] = np.interp(time_s, raw_t, np.asarray(x[start_sample : end_sample + 1], dtype=float))
    return pd.DataFrame(out)


def flexor_sum(envelopes: Mapping[str, np.ndarray]) -> np.ndarray:
    """Sum of the recorded flexors' normalised envelopes (the signal of EMG-based segmentation)."""
    present = [m for m in FLEXORS if m in envelopes]
    if not present:
        raise PreprocessingError(
            f"EMG-based segmentation needs at least one recorded elbow flexor ({', '.join(FLEXORS)})"
        )
    return np.sum([envelopes[m] for m in present], axis=0)


@dataclass(frozen=True)
class TrialEnvelopes:
    """Whole-trial signals of one trial after preprocessing (kept for QC figures and screening)."""

    trial: str
    sampling_rate_hz: float
    envelopes_mv: dict[str, np.ndarray]  # linear envelopes before normalisation
    normalised: dict[str, np.ndarray]  # divided by the participant's normalisers
    angle_deg: np.ndarray | None
    cycles: pd.DataFrame  # with the plausibility flags (:func:`flag_implausible_cycles`)


@dataclass(frozen=True)
class ParticipantPreprocessing:
    """Everything preprocessing produces for one participant."""

    participant_id: str
    activations: pd.DataFrame  # the `activations.parquet` table (docs/DESIGN.md)
    cycles: pd.DataFrame  # the `cycles.tsv` table (with the plausibility flags)
    normalisers_mv: dict[str, float]
    absent_muscles: tuple[str, ...]
    trials: tuple[TrialEnvelopes, ...]
    negative_envelope_samples: dict[str, int]  # samples below 0 before clipping, over all trials
    negative_envelope_min: dict[str, float] = field(default_factory=dict)  # lowest normalised value, <= 0


def preprocess_participant(
    recordings: Sequence,
    *,
    filters: FilterSpec,
    segmentation: SegmentationSpec,
    segmentation_source: Literal["angle", "emg"],
    dt_s: float,
    muscles: Sequence[str],
) -> ParticipantPreprocessing:
    """Run the §2.2 chain on all trials of one participant.

    Args:
        recordings: :class:`emgsim.emg.readers.Recording` objects of one participant (at least one trial).
        filters: band-pass and envelope parameters.
        segmentation: cycle-detection parameters.
        segmentation_source: ``angle`` (goniometer) or ``emg`` (summed flexor envelope).
        dt_s: simulation time step onto which every cycle is resampled (s).
        muscles: model muscle names; muscles a participant did not record get activation 0 (paper §2.3).

    Returns:
        :class:`ParticipantPreprocessing`; its ``activations`` table has one row per resampled sample of every
        detected cycle, in the column order ``trial, cycle, time_s, phase_pct, <muscles>, [angle_deg]``; its
        ``cycles`` table flags every cycle outside the plausibility bounds (:func:`flag_implausible_cycles`):
        such cycles are kept, flagged, never dropped silently.
    """
    if not recordings:
        raise PreprocessingError("no trials to preprocess")
    pid = recordings[0].participant_id
    envelopes = []
    for rec in recordings:
        check_filterable(rec, filters=filters, segmentation=segmentation)
        env = {}
        for m, x in rec.emg_mv.items():
            env[m] = linear_envelope(x, sampling_rate_hz=rec.sampling_rate_hz, spec=filters)
            if not np.all(np.isfinite(env[m])):
                raise PreprocessingError(
                    f"participant {pid!r}, {rec.path}: muscle {m}: the envelope is not finite (overflow in "
                    f"the filters): check the EMG values"
                )
        envelopes.append(env)
    try:
        norms = normalisers(envelopes)
    except PreprocessingError as exc:
        files = ", ".join(str(rec.path) for rec in recordings)
        raise PreprocessingError(f"participant {pid!r} ({files}): {exc}") from None
    absent = tuple(m for m in muscles if m not in norms)
    negative = {m: int(sum(int(np.sum(env[m] < 0)) for env in envelopes if m in env)) for m in norms}
    lowest = {
        m: min(0.0, min(float(np.min(env[m])) for env in envelopes if m in env) / norms[m]) for m in norms
    }

    trials, act_parts, cycle_parts = [], [], []
    for rec, env in zip(recordings, envelopes, strict=True):
        # activations are excitations in [0, 1]: the filter undershoot below 0 is clipped (and counted above);
        # the maximum is 1 by construction
        normed = {m: np.clip(normalise(env[m], norms[m]), 0.0, 1.0) for m in env}
        if segmentation_source == "angle":
            if rec.angle_deg is None:
                raise PreprocessingError(
                    f"participant {pid!r}, {rec.path}: segmentation 'angle' needs an angle channel; this "
                    "trial has none (set segmentation to 'emg' in config/participants.tsv)"
                )
            cycles = segment_cycles_from_angle(
                rec.angle_deg, sampling_rate_hz=rec.sampling_rate_hz, spec=segmentation
            )
        elif segmentation_source == "emg":
            cycles = segment_cycles_from_emg(
                flexor_sum(normed), sampling_rate_hz=rec.sampling_rate_hz, spec=segmentation
            )
        else:
            raise PreprocessingError(f"segmentation must be 'angle' or 'emg', got {segmentation_source!r}")
        if cycles.empty:
            raise PreprocessingError(
                f"participant {pid!r}, {rec.path}: no movement cycle detected (segmentation by "
                f"{segmentation_source})"
            )
        cycles = flag_implausible_cycles(cycles, spec=segmentation)
        n_samples = len(next(iter(normed.values())))
        signals = {m: normed.get(m, np.zeros(n_samples)) for m in muscles}
        if rec.angle_deg is not None:
            signals["angle_deg"] = rec.angle_deg
        for c in cycles.itertuples(index=False):
            part = resample_cycle(
                signals,
                start_sample=c.start_sample,
                end_sample=c.end_sample,
                sampling_rate_hz=rec.sampling_rate_hz,
                dt_s=dt_s,
            )
            part.insert(0, "cycle", int(c.cycle))
            part.insert(0, "trial", rec.trial)
            act_parts.append(part)
        cyc = cycles.copy()
        cyc.insert(0, "trial", rec.trial)
        cyc.insert(0, "participant_id", pid)
        cycle_parts.append(cyc)
        trials.append(
            TrialEnvelopes(
                trial=rec.trial,
                sampling_rate_hz=rec.sampling_rate_hz,
                envelopes_mv=env,
                normalised=normed,
                angle_deg=rec.angle_deg,
                cycles=cycles,
            )
        )
    activations = pd.concat(act_parts, ignore_index=True)
    return ParticipantPreprocessing(
        participant_id=pid,
        activations=activations,
        cycles=pd.concat(cycle_parts, ignore_index=True),
        normalisers_mv=norms,
        absent_muscles=absent,
        trials=tuple(trials),
        negative_envelope_samples=negative,
        negative_envelope_min=lowest,
    )


def check_filterable(recording: Any, *, filters: FilterSpec, segmentation: SegmentationSpec) -> None:
    """Check that one recording can be filtered and segmented, naming its participant and file.

    Raises:
        PreprocessingError: the sampling rate is too low for the band-pass (Nyquist at or below its upper
            cut-off), the envelope or angle low-pass cut-off is at or above Nyquist, an EMG channel is not
            finite, above :data:`MAX_EMG_MAGNITUDE_MV` or constant over the trial (a zero or dead channel).
    """
    where = f"participant {recording.participant_id!r}, {recording.path}"
    fs = float(recording.sampling_rate_hz)
    try:
        bandpass_sos(sampling_rate_hz=fs, spec=filters)
        lowpass_sos(sampling_rate_hz=fs, cutoff_hz=filters.envelope_cutoff_hz, order=filters.envelope_order)
        if recording.angle_deg is not None:
            lowpass_sos(sampling_rate_hz=fs, cutoff_hz=segmentation.angle_lowpass_hz, order=2)
    except PreprocessingError as exc:
        raise PreprocessingError(
            f"{where}: {exc} (sampling_rate_hz={fs:g} in the participants sheet; preprocess.bandpass_high_hz="
            f"{filters.bandpass_high_hz:g}, envelope_cutoff_hz={filters.envelope_cutoff_hz:g}, "
            f"segmentation.angle_lowpass_hz={segmentation.angle_lowpass_hz:g} in the config)"
        ) from None
    for m, x in recording.emg_mv.items():
        x = np.asarray(x, dtype=float)
        bad = np.flatnonzero(~np.isfinite(x))
        if bad.size:
            raise PreprocessingError(f"{where}: muscle {m}: sample {int(bad[0])} is {x[bad[0]]!r}")
        peak = int(np.argmax(np.abs(x)))
        if abs(x[peak]) > MAX_EMG_MAGNITUDE_MV:
            raise PreprocessingError(
                f"{where}: muscle {m}: |EMG| reaches {abs(x[peak]):.6g} mV at sample {peak}, above the "
                f"{MAX_EMG_MAGNITUDE_MV:g} mV preprocessing can filter (read the trial with "
                f"io.emg_plausible_max_mv to find the unit error)"
            )
        if x.size and float(np.max(x)) == float(np.min(x)):
            raise PreprocessingError(
                f"{where}: muscle {m}: the EMG channel is constant ({x[0]:g} mV in all {x.size} samples): "
                f"a zero, disconnected or dead channel cannot be normalised; check the sheet's channels "
                f"(drop the muscle for this participant if it was not recorded)"
            )
