"""Signal-quality metrics of raw EMG and of cycles (the measurable side of the paper's §3.1 screening).

Pure functions of arrays: baseline drift, saturation (flat tops, of the EMG and of the goniometer), outliers
(spikes far above the trial's robust scale), low-frequency (motion) power, mains interference, SNR between
active and rest segments (with the rest's level and median frequency, which say whether the rest is quiet),
burst timing jitter across cycles, and the consistency of cycle trajectories and durations.
:mod:`emgsim.study.screening` turns them into pass/fail criteria.

Example (a criterion on a constructed signal):
    >>> x = np.sin(np.linspace(0.0, 20.0 * np.pi, 2000))
    >>> saturation_fraction(x, tolerance_frac=0.001, min_run_samples=5)
    0.0
    >>> saturation_fraction(np.clip(x, -0.5, 0.5), tolerance_frac=0.001, min_run_samples=5) > 0.5
    True
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import pandas as pd

from emgsim.emg.preprocess import FilterSpec, band_pass, low_pass
from emgsim.errors import EmgsimError


# ---------------------------------------------------------------------------------------------------------
# Raw-signal criteria (per trial x muscle)
# ---------------------------------------------------------------------------------------------------------
def segment_masks(
    n_samples: int, cycles: pd.DataFrame, *, sampling_rate_hz: float, guard_s: float
) -> tuple[np.ndarray, np.ndarray]:
    """Boolean masks of the active (inside a cycle) and rest samples of a trial.

    Args:
        n_samples: samples of the trial.
        cycles: the trial's cycles with ``start_sample`` and ``end_sample`` (inclusive), as in ``cycles.tsv``.
        sampling_rate_hz: sampling rate (Hz).
        guard_s: rest excludes samples closer than this to any cycle (s).

    Returns:
        ``(active, rest)``; rest and active never overlap.
    """
    active = np.zeros(n_samples, dtype=bool)
    near = np.zeros(n_samples, dtype=bool)
    guard = int(round(guard_s * sampling_rate_hz))
    for c in cycles.itertuples(index=False):
        start, end = int(c.start_sample), int(c.end_sample)
        if not 0 <= start <= end < n_samples:
            raise EmgsimError(
                f"cycle {c.cycle}: samples {start}..{end} lie outside the trial (0..{n_samples - 1})"
            )
        active[start : end + 1] = True
        near[max(0, start - guard) : min(n_samples, end + guard + 1)] = True
    return active, ~near


def _rms(x: np.ndarray) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if x.size else math.nan


def baseline_drift_ratio(
    emg_mv: np.ndarray,
    *,
    sampling_rate_hz: float,
    active: np.ndarray,
    rest: np.ndarray,
    lowpass_hz: float,
    filters: FilterSpec,
) -> float:
    """Slow-baseline RMS in the rest segments relative to the band-passed EMG RMS in the active segments.

    The baseline is the zero-lag low-pass (``lowpass_hz``, order 2) of the linearly detrended raw EMG: what
    remains of the baseline after detrending (paper §3.1 "stable baseline activity after detrending").

    Returns:
        The ratio (-), ``nan`` if there are no rest or no active samples.
    """
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    detrended = signal.detrend(np.asarray(emg_mv, dtype=float), type="linear")
    baseline = low_pass(detrended, sampling_rate_hz=sampling_rate_hz, cutoff_hz=lowpass_hz, order=2)
    emg = band_pass(detrended, sampling_rate_hz=sampling_rate_hz, spec=filters)
    denominator = _rms(emg[active])
    return _rms(baseline[rest]) / denominator if denominator > 0 else math.nan


def snr_db(
    emg_mv: np.ndarray, *, sampling_rate_hz: float, active: np.ndarray, rest: np.ndarray, filters: FilterSpec
) -> float:
    """Signal-to-noise ratio 20 log10(active / rest RMS), band-passed EMG (dB); ``nan`` without rest."""
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    emg = band_pass(
        signal.detrend(np.asarray(emg_mv, dtype=float)), sampling_rate_hz=sampling_rate_hz, spec=filters
    )
    a, r = _rms(emg[active]), _rms(emg[rest])
    if not (a > 0 and r > 0):
        return math.nan
    return 20.0 * math.log10(a / r)


def rest_level_fraction(envelope: np.ndarray, *, rest: np.ndarray) -> float:
    """Median of the linear envelope over the rest samples / the envelope's maximum over the trial (-).

    A quiet rest (sensor noise, a low tonic co-contraction) sits at a few per cent of the trial's peak; an arm
    that holds a load at rest keeps its flexors active there. ``nan`` without rest samples or with a flat
    envelope.
    """
    env = np.asarray(envelope, dtype=float)
    peak = float(np.max(env)) if env.size else math.nan
    if not (rest.any() and peak > 0):
        return math.nan
    return float(np.median(env[rest])) / peak


def median_frequency_hz(
    x: np.ndarray, *, sampling_rate_hz: float, band_hz: tuple[float, float], segment_s: float
) -> float:
    """Median frequency (Hz) of ``x`` within ``band_hz``: half of the in-band Welch power lies below it.

    The signature of the signal's source: surface EMG has most of its power at 50-150 Hz, white sensor noise
    band-passed to 20-450 Hz has its median near the band's centre. ``nan`` for fewer than 2 samples or no
    in-band power.
    """
    x = np.asarray(x, dtype=float)
    if x.size < 2:
        return math.nan
    f, p = _welch(x, sampling_rate_hz=sampling_rate_hz, segment_s=segment_s)
    sel = (f >= band_hz[0]) & (f <= band_hz[1])
    cum = np.cumsum(p[sel])
    if not (cum.size and cum[-1] > 0):
        return math.nan
    return float(np.interp(0.5 * cum[-1], cum, f[sel]))


def saturation_fraction(x: np.ndarray, *, tolerance_frac: float, min_run_samples: int) -> float:
    """Share of samples in runs of at least ``min_run_samples`` samples at the signal's maximum or minimum.

    A sample is at an extreme when it lies within ``tolerance_frac`` of the range (max - min) of the maximum
    (or minimum). Clipping by an amplifier or ADC leaves such flat tops; a real EMG peak is a single sample.
    This assumes peaks that are sharp at the sampling rate (EMG, >= 20 Hz): the smooth crest of a slow wave
    (a few Hz) would also count as flat.

    Returns:
        Fraction of samples (-) in flat-top runs; 1.0 for a constant signal (nothing but a flat top).
    """
    x = np.asarray(x, dtype=float)
    lo, hi = float(np.min(x)), float(np.max(x))
    span = hi - lo
    if span == 0:
        return 1.0
    tol = tolerance_frac * span
    flagged = 0
    for at_extreme in (x >= hi - tol, x <= lo + tol):
        padded = np.concatenate(([False], at_extreme, [False]))
        edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
        lengths = edges[1::2] - edges[::2]
        flagged += int(lengths[lengths >= min_run_samples].sum())
    return flagged / x.size


#: Scale factor from the median absolute deviation to the standard deviation of a normal distribution.
MAD_TO_SD = 1.4826


def outlier_ratio(x: np.ndarray) -> tuple[float, int, float]:
    """Largest distance of a sample from the trial's median in robust standard deviations.

    The robust SD is 1.4826 x the median absolute deviation (MAD) from the median: a single spike, a dropout
    to a rail or a glitch of a few samples leaves it unchanged, while it dominates ``max |x - median|``. A
    normal signal stays below ~6 robust SDs over 10^6 samples; surface EMG (bursts over a quiet rest) reaches
    a few tens.

    Returns:
        ``(ratio, sample, robust_sd)`` with the sample of the largest distance; ``(nan, sample, 0.0)`` when
        the MAD is zero (more than half of the samples equal the median: nothing to scale by).

    >>> x = np.sin(np.linspace(0.0, 20.0 * np.pi, 2001))
    >>> round(outlier_ratio(x)[0], 2)  # a sine: max 1, MAD sin(pi/4)
    0.95
    >>> x[700] = 1e6
    >>> outlier_ratio(x)[1]
    700
    """
    x = np.asarray(x, dtype=float)
    median = float(np.median(x))
    distance = np.abs(x - median)
    sample = int(np.argmax(distance))
    robust_sd = MAD_TO_SD * float(np.median(distance))
    if not robust_sd > 0:
        return math.nan, sample, 0.0
    return float(distance[sample]) / robust_sd, sample, robust_sd


def saturation_fraction_within(
    x: np.ndarray, mask: np.ndarray, *, tolerance_frac: float, min_run_samples: int
) -> float:
    """:func:`saturation_fraction` of the samples where ``mask`` is true (e.g. inside the movement cycles),
    with the extremes and runs taken over those samples only; a run does not continue across a gap in the
    mask. 0.0 when fewer than 2 samples are masked; 1.0 when they are all equal.

    Used for the goniometer: the arm at rest between cycles is a flat stretch that is not a clipped signal,
    and ``min_run_samples`` is then a duration (the smooth crest of a slow flexion is flat within the
    tolerance for a few tens of ms, a rail for as long as the limb stays beyond it).
    """
    x = np.asarray(x, dtype=float)
    mask = np.asarray(mask, dtype=bool)
    if mask.sum() < 2:
        return 0.0
    inside = x[mask]
    lo, hi = float(np.min(inside)), float(np.max(inside))
    span = hi - lo
    if span == 0:
        return 1.0
    tol = tolerance_frac * span
    flagged = 0
    for at_extreme in (mask & (x >= hi - tol), mask & (x <= lo + tol)):
        padded = np.concatenate(([False], at_extreme, [False]))
        edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
        lengths = edges[1::2] - edges[::2]
        flagged += int(lengths[lengths >= min_run_samples].sum())
    return flagged / int(mask.sum())


def _welch(x: np.ndarray, *, sampling_rate_hz: float, segment_s: float) -> tuple[np.ndarray, np.ndarray]:
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    nperseg = min(len(x), int(round(segment_s * sampling_rate_hz)))
    return signal.welch(x, fs=sampling_rate_hz, nperseg=nperseg, detrend="linear", window="hann")


def _band_power(f: np.ndarray, p: np.ndarray, lo: float, hi: float) -> float:
    sel = (f >= lo) & (f < hi)
    return float(np.sum(p[sel]) * (f[1] - f[0]))


def low_frequency_power_fraction(
    emg_mv: np.ndarray, *, sampling_rate_hz: float, band_hz: tuple[float, float], segment_s: float
) -> float:
    """Share of raw-signal power in ``band_hz`` (motion artefacts, below the 20 Hz band edge).

    The share is taken of the power from ``band_hz[0]`` to the Nyquist frequency (Welch PSD, Hann window,
    segments of ``segment_s`` with linear detrending), so slow baseline drift below ``band_hz[0]`` belongs to
    the baseline criterion and not to this one.
    """
    f, p = _welch(np.asarray(emg_mv, dtype=float), sampling_rate_hz=sampling_rate_hz, segment_s=segment_s)
    total = _band_power(f, p, band_hz[0], math.inf)
    return _band_power(f, p, *band_hz) / total if total > 0 else math.nan


def mains_power_fraction(
    emg_mv: np.ndarray,
    *,
    sampling_rate_hz: float,
    mains_hz: Sequence[float],
    emg_band_hz: tuple[float, float],
    halfwidth_hz: float,
    floor_hz: tuple[float, float],
    segment_s: float,
) -> tuple[float, float]:
    """Power of the mains lines (and harmonics inside the EMG band) above the local floor / EMG-band power.

    For each candidate mains frequency ``f0`` and each harmonic ``k f0`` in the EMG band, the line power is
    the
    PSD integrated over ``k f0 +- halfwidth_hz`` minus the local floor (median PSD over
    ``k f0 +- floor_hz``) over the same width; negative excesses count as zero.

    Returns:
        ``(fraction, f0_hz)`` of the worse candidate (ties: the first).
    """
    f, p = _welch(np.asarray(emg_mv, dtype=float), sampling_rate_hz=sampling_rate_hz, segment_s=segment_s)
    df = f[1] - f[0]
    band_power = _band_power(f, p, *emg_band_hz)
    if not band_power > 0:
        return math.nan, float(mains_hz[0])
    best = (-math.inf, float(mains_hz[0]))
    for f0 in mains_hz:
        excess = 0.0
        k = 1
        while k * f0 <= emg_band_hz[1]:
            fk = k * f0
            k += 1
            if fk < emg_band_hz[0]:
                continue
            line = np.abs(f - fk) <= halfwidth_hz
            dist = np.abs(f - fk)
            floor = np.median(p[(dist >= floor_hz[0]) & (dist <= floor_hz[1])])
            excess += max(0.0, float(np.sum(p[line] - floor) * df))
        fraction = excess / band_power
        if fraction > best[0]:
            best = (fraction, float(f0))
    return best


# ---------------------------------------------------------------------------------------------------------
# Cycle criteria (from the preprocessed activations and cycles)
# ---------------------------------------------------------------------------------------------------------
def burst_onset_offset(
    envelope: np.ndarray, phase_pct: np.ndarray, *, threshold_frac: float
) -> tuple[float, float]:
    """Onset and offset (% cycle) of the burst containing the envelope's maximum within one cycle.

    The threshold is ``min + threshold_frac (max - min)`` of the cycle's envelope; the onset is the last
    upward
    crossing before the maximum (linearly interpolated), the offset the first downward crossing after it.
    A burst already above threshold at the cycle's start (or end) has its onset (offset) at 0 (100) %.
    """
    env = np.asarray(envelope, dtype=float)
    ph = np.asarray(phase_pct, dtype=float)
    lo, hi = float(np.min(env)), float(np.max(env))
    if hi <= lo:
        return math.nan, math.nan
    thr = lo + threshold_frac * (hi - lo)
    peak = int(np.argmax(env))
    below_before = np.flatnonzero(env[: peak + 1] < thr)
    if below_before.size:
        i = int(below_before[-1])
        onset = float(np.interp(thr, [env[i], env[i + 1]], [ph[i], ph[i + 1]]))
    else:
        onset = float(ph[0])
    below_after = np.flatnonzero(env[peak:] < thr)
    if below_after.size:
        j = peak + int(below_after[0])
        offset = float(np.interp(thr, [env[j], env[j - 1]], [ph[j], ph[j - 1]]))
    else:
        offset = float(ph[-1])
    return onset, offset


def cycle_trajectories(activations: pd.DataFrame, column: str, *, n_points: int) -> np.ndarray:
    """Time-normalised trajectories of one column, one row per cycle (0-100 % in ``n_points`` points).

    Args:
        activations: rows of one trial of ``activations.parquet`` (``cycle``, ``phase_pct``, ``column``).
        column: a muscle or ``angle_deg``.
        n_points: points of the normalised cycle.
    """
    grid = np.linspace(0.0, 100.0, n_points)
    rows = []
    for _, part in activations.groupby("cycle", sort=True):
        rows.append(np.interp(grid, part["phase_pct"].to_numpy(), part[column].to_numpy()))
    return np.vstack(rows) if rows else np.empty((0, n_points))


def timing_jitter_pct(
    envelope: np.ndarray,
    cycles: pd.DataFrame,
    *,
    sampling_rate_hz: float,
    threshold_frac: float,
    pre_onset_s: float,
) -> tuple[float, float, int]:
    """SD across the cycles of one trial of the main burst's onset and offset (% cycle), ddof = 1.

    Each cycle's window runs from ``pre_onset_s`` before movement onset to movement completion, so a burst
    that starts before the movement (electromechanical delay, anticipatory activation) gets a negative onset
    instead of being cut at 0 %. Phase is ``100 (sample - onset) / (completion - onset)``.

    Args:
        envelope: the whole-trial linear envelope of one muscle (any unit: the threshold is relative).
        cycles: the trial's cycles (``start_sample``, ``end_sample``), as in ``cycles.tsv``.
        sampling_rate_hz: sampling rate (Hz).
        threshold_frac: burst threshold as a fraction of the window's envelope range (-).
        pre_onset_s: window extension before movement onset (s).

    Returns:
        ``(onset_sd, offset_sd, n_censored)``: ``n_censored`` counts cycles whose burst is above threshold at
        the window's start or end (its onset or offset is then the window edge, which narrows the measured
        jitter). ``(nan, nan, 0)`` when fewer than two cycles have a burst.
    """
    env = np.asarray(envelope, dtype=float)
    pre = int(round(pre_onset_s * sampling_rate_hz))
    onsets, offsets, censored = [], [], 0
    for c in cycles.itertuples(index=False):
        start, end = int(c.start_sample), int(c.end_sample)
        lo = max(0, start - pre)
        idx = np.arange(lo, end + 1)
        phase = 100.0 * (idx - start) / (end - start)
        on, off = burst_onset_offset(env[lo : end + 1], phase, threshold_frac=threshold_frac)
        if math.isfinite(on):
            onsets.append(on)
            offsets.append(off)
            censored += int(on <= phase[0] or off >= phase[-1])
    if len(onsets) < 2:
        return math.nan, math.nan, 0
    return float(np.std(onsets, ddof=1)), float(np.std(offsets, ddof=1)), censored


def angle_correlation_min(trajectories: np.ndarray) -> float:
    """Lowest Pearson correlation of a cycle's normalised angle with the mean of the trial's cycles."""
    if trajectories.shape[0] < 2:
        return math.nan
    mean = trajectories.mean(axis=0)
    return float(min(np.corrcoef(row, mean)[0, 1] for row in trajectories))


def duration_cv(durations_s: np.ndarray) -> float:
    """Coefficient of variation (SD, ddof 1, / mean) of cycle durations; ``nan`` below 2 cycles."""
    d = np.asarray(durations_s, dtype=float)
    return float(np.std(d, ddof=1) / np.mean(d)) if d.size >= 2 else math.nan
