"""Outcome measures of one simulated movement cycle (paper §2.5, §2.8).

Every function here is pure: it reads a simulation table (the ``emgsim.biomech.simulate`` output contract, see
``docs/DESIGN.md``) and returns numbers; nothing is written to disk.

Definitions (all documented here because the paper states the measures but not their formulas):

* ``rom_deg``: ``max(angle) - min(angle)`` over the cycle (§2.5 "elbow range of motion").
* ``peak_flexion_deg`` / ``time_to_peak_flexion_s`` / ``peak_flexion_phase_pct``: maximum of the elbow angle
  and its time from cycle onset (§2.5, Table 3). The time and value are refined by a parabola through the
  grid maximum and its two neighbours (sub-sample accuracy; no refinement at the cycle ends).
* ``peak_moment_nm`` / ``time_to_peak_moment_s``: maximum of ``net_moment_nm`` (peak net elbow *flexion*
  moment, §3.1.2, Table 4), same refinement.
* ``oscillation_index`` (dimensionless; the paper reports values 0.07-0.09 without a definition, so its
  values cannot be recomputed from its data): the RMS of the net moment's high-frequency residual divided
  by the peak magnitude of its low-frequency trend,
  ``OI = RMS(M - T) / max|T|`` with ``T`` the zero-phase Butterworth low-pass of ``M`` at
  ``OutcomeParams.trend_cutoff_hz``. A smooth voluntary moment gives OI close to 0; a sinusoidal tremor of
  amplitude ``A`` on a trend of peak ``P`` over the whole cycle gives ``A / (sqrt(2) P)``.
* ``tremor_moment_amplitude_nm`` / ``tremor_moment_frequency_hz``: within the tremor windows only, the
  residual ``M - T`` is searched for its dominant sinusoid: a coarse estimate from the summed Hann-windowed
  periodograms of the windows (zero padded to ``spectrum_resolution_hz``), refined by non-linear least
  squares (the maximum-likelihood frequency estimator for a sinusoid in white noise; each window has its own
  phase and offset). The amplitude is the least-squares sinusoid amplitude, combined over windows as an RMS
  weighted by window length. The same for the angle (``tremor_angle_*``). The configured tremor frequency is
  *not* used by the estimator; it is only compared with the estimate (``tremor_frequency_error_hz``).
* ``return_error_deg``: final minus initial angle (§3.1.1 "full return to the starting position").
* ``half_peak_moment_duration_s``: total time with the net moment at or above half its own peak (the
  "duration of elevated flexion moment" of §3.3); NaN when the peak is not positive.
* ``{m}_peak_excitation``, ``{m}_mean_excitation``, ``{m}_peak_excitation_phase_pct`` for each model muscle:
  the prescribed neural input (what the paper's Figs. 2, 5, 10 call "activation"), to check the scenario
  claims of §3.1, §3.2, §3.4. NaN when the table has no ``{m}_excitation`` column (the minimal tables of
  the unit tests); an absent muscle (all zero) has peak and mean 0 and phase 0.

The waveform similarity to the healthy baseline (§2.8) is :func:`similarity_to_baseline`; the tidy table
over participants and scenarios, relative to each participant's own baseline, is :func:`outcomes_table`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass, field, fields

import numpy as np
import pandas as pd

from emgsim import MUSCLES
from emgsim.config import config_block
from emgsim.errors import EmgsimError

__all__ = [
    "OutcomeParams",
    "ScenarioRun",
    "SimulationTableError",
    "TremorEstimate",
    "cycle_outcomes",
    "estimate_tremor",
    "low_frequency_trend",
    "oscillation_index",
    "outcomes_table",
    "outcomes_wide",
    "similarity_to_baseline",
    "time_normalise",
    "validate_simulation",
]

#: Columns of the simulation table that the outcome measures read (docs/DESIGN.md).
REQUIRED_COLUMNS: tuple[str, ...] = ("time_s", "angle_deg", "net_moment_nm")
#: The full simulation-table contract (docs/DESIGN.md); only checked by :func:`validate_simulation` when
#: ``full_contract=True``.
CONTRACT_COLUMNS: tuple[str, ...] = (
    "time_s",
    "angle_deg",
    "velocity_deg_s",
    *(
        f"{m}_{q}"
        for m in MUSCLES
        for q in ("excitation", "activation", "fiber_length_m", "force_n", "moment_nm")
    ),
    "passive_moment_nm",
    "net_muscle_moment_nm",
    "net_moment_nm",
)

#: Measures that describe tremor and exist only for scenarios given tremor windows.
TREMOR_MEASURES: tuple[str, ...] = (
    "tremor_moment_amplitude_nm",
    "tremor_moment_frequency_hz",
    "tremor_angle_amplitude_deg",
    "tremor_angle_frequency_hz",
    "tremor_frequency_error_hz",
)


class SimulationTableError(EmgsimError):
    """A simulation table does not meet the contract of docs/DESIGN.md (message names the field)."""


@dataclass(frozen=True)
class OutcomeParams:
    """Parameters of the outcome measures (config section ``outcomes``).

    Attributes:
        trend_cutoff_hz: cut-off of the zero-phase low-pass that defines the low-frequency trend of the net
            moment (Hz). Must lie between the movement content (one flexion-extension cycle of ~1-3 s,
            §2.2) and the tremor band.
        trend_filter_order: order of the Butterworth trend filter (applied forward and backward, so the
            effective order is twice this).
        tremor_band_hz: (low, high) frequency range searched for the dominant tremor component (Hz); it
            encloses the 4-12 Hz of pathological tremor (§2.4.4, refs [17,18]) with a margin.
        spectrum_resolution_hz: bin spacing of the zero-padded coarse periodogram (Hz).
        min_window_periods: a tremor window shorter than this many periods of ``tremor_band_hz[0]`` is
            rejected (too short to estimate a frequency).
    """

    trend_cutoff_hz: float
    trend_filter_order: int
    tremor_band_hz: tuple[float, float]
    spectrum_resolution_hz: float
    min_window_periods: float

    @classmethod
    def from_mapping(cls, config: Mapping[str, object], *, where: str = "config outcomes") -> OutcomeParams:
        """Build from a config mapping (e.g. the ``outcomes`` section of config.yaml).

        Args:
            config: keys are the attribute names; missing keys take the schema's defaults
                (:func:`emgsim.config.config_block`).
            where: label of the config section for error messages.

        Returns:
            The validated parameters.

        Raises:
            ValueError: an unknown key (named) or an invalid value.
        """
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(config) - known)
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {unknown}; expected some of {sorted(known)}")
        kwargs = {**config_block({}, "outcomes"), **config}
        if "tremor_band_hz" in kwargs:
            band = kwargs["tremor_band_hz"]
            if not isinstance(band, Sequence) or len(band) != 2:
                raise ValueError(f"{where}.tremor_band_hz: expected [low, high] in Hz, got {band!r}")
            kwargs["tremor_band_hz"] = (float(band[0]), float(band[1]))
        return cls(**kwargs)

    def __post_init__(self) -> None:
        lo, hi = self.tremor_band_hz
        if not (self.trend_cutoff_hz > 0 and math.isfinite(self.trend_cutoff_hz)):
            raise ValueError(f"outcomes.trend_cutoff_hz must be > 0, got {self.trend_cutoff_hz}")
        if self.trend_filter_order < 1:
            raise ValueError(f"outcomes.trend_filter_order must be >= 1, got {self.trend_filter_order}")
        if not (0 < lo < hi):
            raise ValueError(f"outcomes.tremor_band_hz must be (low, high) with 0 < low < high, got {lo, hi}")
        if self.trend_cutoff_hz >= lo:
            raise ValueError(
                f"outcomes.trend_cutoff_hz ({self.trend_cutoff_hz} Hz) must be below the tremor band's low "
                f"edge ({lo} Hz), otherwise the trend absorbs the tremor"
            )
        if self.spectrum_resolution_hz <= 0:
            raise ValueError(f"outcomes.spectrum_resolution_hz must be > 0: {self.spectrum_resolution_hz}")
        if self.min_window_periods <= 0:
            raise ValueError(f"outcomes.min_window_periods must be > 0, got {self.min_window_periods}")


@dataclass(frozen=True)
class TremorEstimate:
    """Dominant sinusoid of a signal's residual within the tremor windows.

    Attributes:
        frequency_hz: estimated frequency (Hz).
        amplitude: sinusoid amplitude in the signal's unit (RMS over windows, weighted by window length).
        window_amplitudes: amplitude in each window, in window order.
    """

    frequency_hz: float
    amplitude: float
    window_amplitudes: tuple[float, ...] = field(default_factory=tuple)


# ----------------------------------------------------------------------------------------------------------
# validation and basic signal helpers


def validate_simulation(sim: pd.DataFrame, *, name: str = "simulation", full_contract: bool = False) -> float:
    """Check a simulation table and return its sampling rate.

    Args:
        sim: simulation table (one cycle, ``time_s`` from 0, uniform steps).
        name: label used in error messages (e.g. ``"P01/weakness_20"``).
        full_contract: also require every column of the DESIGN.md contract, not only those read here.

    Returns:
        Sampling rate in Hz.

    Raises:
        SimulationTableError: a column is missing or non-finite, time does not start at 0, is not strictly
            increasing and uniform, or there are fewer than 8 samples.
    """
    columns = CONTRACT_COLUMNS if full_contract else REQUIRED_COLUMNS
    missing = [c for c in columns if c not in sim.columns]
    if missing:
        raise SimulationTableError(f"{name}: missing column(s) {missing}; expected docs/DESIGN.md columns")
    if len(sim) < 8:
        raise SimulationTableError(f"{name}: {len(sim)} rows; expected at least 8 samples of one cycle")
    for c in columns:
        values = sim[c].to_numpy(dtype=float)
        bad = ~np.isfinite(values)
        if bad.any():
            raise SimulationTableError(
                f"{name}: column {c!r} has {int(bad.sum())} non-finite value(s), "
                f"first at row {int(np.argmax(bad))}"
            )
    t = sim["time_s"].to_numpy(dtype=float)
    if abs(t[0]) > 1e-9:
        raise SimulationTableError(f"{name}: time_s must start at 0 (cycle onset), starts at {t[0]}")
    dt = np.diff(t)
    if np.any(dt <= 0):
        raise SimulationTableError(f"{name}: time_s must be strictly increasing")
    step = (t[-1] - t[0]) / (len(t) - 1)
    if np.max(np.abs(dt - step)) > 1e-6 * step + 1e-12:
        raise SimulationTableError(
            f"{name}: time_s must be uniformly sampled (steps range {dt.min():.6g}-{dt.max():.6g} s)"
        )
    return 1.0 / step


def low_frequency_trend(
    values: np.ndarray, *, sampling_rate_hz: float, cutoff_hz: float, order: int
) -> np.ndarray:
    """Zero-phase Butterworth low-pass trend of a one-cycle signal.

    The ends are extended by odd reflection over ``3 / cutoff_hz`` seconds (at most the signal length), which
    keeps value and slope continuous and so avoids start-up transients of the long low-pass response.

    Args:
        values: signal samples (any unit).
        sampling_rate_hz: sampling rate (Hz).
        cutoff_hz: low-pass cut-off (Hz), below the Nyquist frequency.
        order: Butterworth order (per pass).

    Returns:
        The trend, same shape and unit as ``values``.
    """
    x = np.asarray(values, dtype=float)
    nyquist = sampling_rate_hz / 2.0
    if not 0 < cutoff_hz < nyquist:
        raise ValueError(f"cutoff_hz must be in (0, {nyquist}) Hz for sampling_rate_hz={sampling_rate_hz}")
    # imported here: the paper jobs import this module for outcomes_wide only (1 CPU-s each; issue 17)
    from scipy import signal

    sos = signal.butter(order, cutoff_hz, btype="low", fs=sampling_rate_hz, output="sos")
    padlen = min(len(x) - 1, int(math.ceil(3.0 * sampling_rate_hz / cutoff_hz)))
    return signal.sosfiltfilt(sos, x, padtype="odd", padlen=padlen)


def _peak(t: np.ndarray, y: np.ndarray) -> tuple[float, float]:
    """Maximum of ``y`` and its time, refined by a parabola through the grid maximum and its neighbours.

    Returns:
        (time, value); the first grid maximum is used when it is attained more than once.
    """
    i = int(np.argmax(y))
    if 0 < i < len(y) - 1:
        y0, y1, y2 = y[i - 1], y[i], y[i + 1]
        denom = y0 - 2.0 * y1 + y2
        if denom < 0:
            delta = 0.5 * (y0 - y2) / denom
            step = t[i + 1] - t[i]
            return float(t[i] + delta * step), float(y1 - 0.25 * (y0 - y2) * delta)
    return float(t[i]), float(y[i])


def oscillation_index(
    moment_nm: np.ndarray, *, sampling_rate_hz: float, trend_cutoff_hz: float, trend_filter_order: int
) -> float:
    """Oscillation index ``RMS(M - T) / max|T|`` of a net-moment cycle (dimensionless; module docstring).

    Args:
        moment_nm: net elbow moment samples (N m).
        sampling_rate_hz: sampling rate (Hz).
        trend_cutoff_hz: cut-off of the trend low-pass (Hz).
        trend_filter_order: Butterworth order of the trend filter.

    Returns:
        The index; NaN when the trend is identically zero (index undefined).

    Example:
        >>> t = np.arange(0.0, 2.0, 0.002)
        >>> m = 60 * np.sin(np.pi * t / 2.0) + 3 * np.sin(2 * np.pi * 8.0 * t)  # tremor 3 N m at 8 Hz
        >>> kw = dict(sampling_rate_hz=500.0, trend_cutoff_hz=2.0, trend_filter_order=4)
        >>> round(oscillation_index(m, **kw), 3)  # 3 / (sqrt(2) * 60) = 0.035
        0.035
    """
    m = np.asarray(moment_nm, dtype=float)
    trend = low_frequency_trend(
        m, sampling_rate_hz=sampling_rate_hz, cutoff_hz=trend_cutoff_hz, order=trend_filter_order
    )
    scale = float(np.max(np.abs(trend)))
    if scale == 0.0:
        return float("nan")
    return float(np.sqrt(np.mean((m - trend) ** 2)) / scale)


def _window_masks(
    phase_pct: np.ndarray, windows_pct: Sequence[tuple[float, float]], *, name: str
) -> list[np.ndarray]:
    """Boolean masks of the samples inside each phase window ``[lo, hi)`` (``hi`` included at 100 %)."""
    masks = []
    for k, window in enumerate(windows_pct):
        if len(window) != 2:
            raise ValueError(f"{name}: tremor window {k} must be (start_pct, end_pct), got {window!r}")
        lo, hi = float(window[0]), float(window[1])
        if not (0.0 <= lo < hi <= 100.0):
            raise ValueError(f"{name}: tremor window {k} = {window!r}; expected 0 <= start < end <= 100 (%)")
        mask = (phase_pct >= lo) & ((phase_pct < hi) | (hi >= 100.0))
        masks.append(mask)
    return masks


def _sinusoid_fit(t: np.ndarray, y: np.ndarray, frequency_hz: float) -> tuple[float, float]:
    """Least-squares fit ``a sin + b cos + c`` at a fixed frequency.

    Returns:
        (amplitude ``sqrt(a^2 + b^2)``, explained sum of squares beyond the constant).
    """
    w = 2.0 * math.pi * frequency_hz
    design = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    coef, *_ = np.linalg.lstsq(design, y, rcond=None)
    centred = y - y.mean()
    rss = float(np.sum((y - design @ coef) ** 2))
    return float(math.hypot(coef[0], coef[1])), float(np.sum(centred**2) - rss)


def estimate_tremor(
    time_s: np.ndarray,
    residual: np.ndarray,
    masks: Sequence[np.ndarray],
    *,
    sampling_rate_hz: float,
    band_hz: tuple[float, float],
    resolution_hz: float,
) -> TremorEstimate:
    """Dominant sinusoid of a (detrended) residual within the given sample windows.

    Args:
        time_s: sample times (s).
        residual: signal minus its low-frequency trend.
        masks: one boolean mask per window (contiguous samples).
        sampling_rate_hz: sampling rate (Hz).
        band_hz: frequency range searched (Hz).
        resolution_hz: coarse periodogram bin spacing (Hz).

    Returns:
        The :class:`TremorEstimate` (amplitude in the residual's unit).
    """
    lo, hi = band_hz
    hi = min(hi, 0.5 * sampling_rate_hz * 0.999)
    n_max = max(int(m.sum()) for m in masks)
    nfft = 1 << int(math.ceil(math.log2(max(n_max, sampling_rate_hz / resolution_hz))))
    freqs = np.fft.rfftfreq(nfft, d=1.0 / sampling_rate_hz)
    power = np.zeros_like(freqs)
    segments = []
    for mask in masks:
        t_w, y_w = time_s[mask], residual[mask]
        segments.append((t_w, y_w))
        taper = np.hanning(len(y_w))
        spec = np.fft.rfft((y_w - y_w.mean()) * taper, n=nfft)
        power += np.abs(spec) ** 2 / np.sum(taper) ** 2
    in_band = (freqs >= lo) & (freqs <= hi)
    if not in_band.any():
        raise ValueError(f"tremor band {band_hz} Hz holds no periodogram bin at {sampling_rate_hz} Hz")
    f0 = float(freqs[in_band][np.argmax(power[in_band])])
    bin_hz = freqs[1] - freqs[0]

    def negative_explained(f: float) -> float:
        return -sum(_sinusoid_fit(t_w, y_w, f)[1] for t_w, y_w in segments)

    bracket = (max(lo, f0 - 1.5 * bin_hz), min(hi, f0 + 1.5 * bin_hz))
    from scipy import optimize  # imported here, as scipy.signal in low_frequency_trend

    res = optimize.minimize_scalar(
        negative_explained, bounds=bracket, method="bounded", options={"xatol": 1e-6}
    )
    f_hat = float(res.x) if negative_explained(float(res.x)) <= negative_explained(f0) else f0
    amplitudes = tuple(_sinusoid_fit(t_w, y_w, f_hat)[0] for t_w, y_w in segments)
    lengths = np.array([len(t_w) for t_w, _ in segments], dtype=float)
    amplitude = float(np.sqrt(np.sum(lengths * np.square(amplitudes)) / lengths.sum()))
    return TremorEstimate(frequency_hz=f_hat, amplitude=amplitude, window_amplitudes=amplitudes)


# ----------------------------------------------------------------------------------------------------------
# per-cycle outcomes


def cycle_outcomes(
    sim: pd.DataFrame,
    *,
    tremor_windows_pct: Sequence[tuple[float, float]] | None = None,
    tremor_frequency_hz: float | None = None,
    params: OutcomeParams,
    name: str = "simulation",
) -> dict[str, float]:
    """Outcome measures of one simulated movement cycle (definitions in the module docstring).

    Args:
        sim: simulation table (docs/DESIGN.md), one cycle with ``time_s`` from 0 on a uniform grid.
        tremor_windows_pct: phase windows (percent of the cycle) in which tremor was applied, e.g.
            ``[(20, 60), (60, 85)]`` (§2.4.4); ``None`` for scenarios without tremor.
        tremor_frequency_hz: the scenario's configured tremor frequency (Hz); only used to report
            ``tremor_frequency_error_hz``, never by the estimator.
        params: :class:`OutcomeParams`.
        name: label for error messages.

    Returns:
        Mapping measure -> value: ``cycle_duration_s, rom_deg, min_angle_deg, peak_flexion_deg,
        time_to_peak_flexion_s, peak_flexion_phase_pct, peak_moment_nm, time_to_peak_moment_s,
        peak_moment_phase_pct, min_moment_nm, oscillation_index, return_error_deg,
        half_peak_moment_duration_s``, the excitation measures of each muscle and the
        :data:`TREMOR_MEASURES` (NaN when no tremor windows are given).

    Raises:
        SimulationTableError: the table breaks the contract.
        ValueError: invalid tremor windows (outside 0-100 %, too short for the band) or frequency.
    """
    fs = validate_simulation(sim, name=name)
    t = sim["time_s"].to_numpy(dtype=float)
    angle = sim["angle_deg"].to_numpy(dtype=float)
    moment = sim["net_moment_nm"].to_numpy(dtype=float)
    duration = float(t[-1] - t[0])
    t_flex, peak_flex = _peak(t, angle)
    t_mom, peak_mom = _peak(t, moment)
    out: dict[str, float] = {
        "cycle_duration_s": duration,
        "rom_deg": float(angle.max() - angle.min()),
        "min_angle_deg": float(angle.min()),
        "peak_flexion_deg": peak_flex,
        "time_to_peak_flexion_s": t_flex,
        "peak_flexion_phase_pct": 100.0 * t_flex / duration,
        "peak_moment_nm": peak_mom,
        "time_to_peak_moment_s": t_mom,
        "peak_moment_phase_pct": 100.0 * t_mom / duration,
        "min_moment_nm": float(moment.min()),
        "oscillation_index": oscillation_index(
            moment,
            sampling_rate_hz=fs,
            trend_cutoff_hz=params.trend_cutoff_hz,
            trend_filter_order=params.trend_filter_order,
        ),
        "return_error_deg": float(angle[-1] - angle[0]),
        "half_peak_moment_duration_s": (
            float(np.count_nonzero(moment >= 0.5 * peak_mom)) * duration / (len(t) - 1)
            if peak_mom > 0
            else float("nan")
        ),
    }
    for m in MUSCLES:
        column = f"{m}_excitation"
        if column in sim.columns:
            u = sim[column].to_numpy(dtype=float)
            if not np.all(np.isfinite(u)):
                raise SimulationTableError(f"{name}: column {column!r} has non-finite values")
            out[f"{m}_peak_excitation"] = float(u.max())
            out[f"{m}_mean_excitation"] = float(u.mean())
            out[f"{m}_peak_excitation_phase_pct"] = 100.0 * float(t[int(np.argmax(u))]) / duration
        else:
            out[f"{m}_peak_excitation"] = float("nan")
            out[f"{m}_mean_excitation"] = float("nan")
            out[f"{m}_peak_excitation_phase_pct"] = float("nan")
    out.update(dict.fromkeys(TREMOR_MEASURES, float("nan")))
    if tremor_windows_pct is None:
        if tremor_frequency_hz is not None:
            raise ValueError(f"{name}: tremor_frequency_hz given without tremor_windows_pct")
        return out
    if len(tremor_windows_pct) == 0:
        raise ValueError(f"{name}: tremor_windows_pct is empty; pass None for scenarios without tremor")
    if tremor_frequency_hz is not None and not (0 < tremor_frequency_hz < math.inf):
        raise ValueError(f"{name}: tremor_frequency_hz must be a positive number, got {tremor_frequency_hz}")
    phase = 100.0 * t / duration
    masks = _window_masks(phase, tremor_windows_pct, name=name)
    min_samples = params.min_window_periods * fs / params.tremor_band_hz[0]
    for k, mask in enumerate(masks):
        if mask.sum() < min_samples:
            raise ValueError(
                f"{name}: tremor window {k} {tuple(tremor_windows_pct[k])} % holds {int(mask.sum())} "
                f"samples; "
                f"expected at least {min_samples:.0f} ({params.min_window_periods} periods of "
                f"{params.tremor_band_hz[0]} Hz)"
            )
    for key, values in (("moment", moment), ("angle", angle)):
        trend = low_frequency_trend(
            values, sampling_rate_hz=fs, cutoff_hz=params.trend_cutoff_hz, order=params.trend_filter_order
        )
        est = estimate_tremor(
            t,
            values - trend,
            masks,
            sampling_rate_hz=fs,
            band_hz=params.tremor_band_hz,
            resolution_hz=params.spectrum_resolution_hz,
        )
        unit = "nm" if key == "moment" else "deg"
        out[f"tremor_{key}_amplitude_{unit}"] = est.amplitude
        out[f"tremor_{key}_frequency_hz"] = est.frequency_hz
    if tremor_frequency_hz is not None:
        out["tremor_frequency_error_hz"] = out["tremor_moment_frequency_hz"] - float(tremor_frequency_hz)
    return out


# ----------------------------------------------------------------------------------------------------------
# waveform similarity (§2.8)


def time_normalise(sim: pd.DataFrame, column: str, *, n_points: int = 101) -> np.ndarray:
    """Resample one column of a cycle onto ``n_points`` equally spaced phase points 0-100 % (linear).

    Args:
        sim: simulation table (``time_s`` from 0).
        column: column to resample.
        n_points: number of phase points (>= 2); 101 gives 1 % steps.

    Returns:
        The resampled values.
    """
    if n_points < 2:
        raise ValueError(f"n_points must be >= 2, got {n_points}")
    t = sim["time_s"].to_numpy(dtype=float)
    phase = 100.0 * (t - t[0]) / (t[-1] - t[0])
    return np.interp(np.linspace(0.0, 100.0, n_points), phase, sim[column].to_numpy(dtype=float))


def _pearson(x: np.ndarray, y: np.ndarray) -> float:
    """Pearson correlation; NaN when either series is constant (correlation undefined)."""
    dx, dy = x - x.mean(), y - y.mean()
    denom = math.sqrt(float(np.sum(dx**2)) * float(np.sum(dy**2)))
    if denom == 0.0:
        return float("nan")
    return float(np.sum(dx * dy) / denom)


def similarity_to_baseline(
    sim: pd.DataFrame, baseline: pd.DataFrame, *, n_points: int = 101, name: str = "simulation"
) -> dict[str, float]:
    """Waveform similarity of a cycle to the healthy baseline cycle, both time-normalised (§2.8).

    Args:
        sim: simulation table of the scenario.
        baseline: simulation table of the same participant's healthy baseline.
        n_points: phase points of the time normalisation.
        name: label for error messages.

    Returns:
        ``angle_correlation`` and ``moment_correlation`` (Pearson r; NaN if a waveform is constant),
        ``angle_rmse_deg`` and ``moment_rmse_nm`` (RMS difference over the normalised cycle),
        ``angle_max_deviation_deg`` (largest |angle - baseline angle|), ``angle_max_deviation_phase_pct``
        (where it occurs) and ``angle_end_deviation_deg`` (largest deviation within the first and last 5 % of
        the cycle, i.e. at movement initiation and termination, §3.2).
    """
    validate_simulation(sim, name=name)
    validate_simulation(baseline, name=f"{name} (baseline)")
    out: dict[str, float] = {}
    for column, key, unit in (("angle_deg", "angle", "deg"), ("net_moment_nm", "moment", "nm")):
        x = time_normalise(sim, column, n_points=n_points)
        y = time_normalise(baseline, column, n_points=n_points)
        out[f"{key}_correlation"] = _pearson(x, y)
        out[f"{key}_rmse_{unit}"] = float(np.sqrt(np.mean((x - y) ** 2)))
        if key == "angle":
            dev = np.abs(x - y)
            phase = np.linspace(0.0, 100.0, n_points)
            i = int(np.argmax(dev))
            out["angle_max_deviation_deg"] = float(dev[i])
            out["angle_max_deviation_phase_pct"] = float(phase[i])
            ends = (phase <= 5.0) | (phase >= 95.0)
            out["angle_end_deviation_deg"] = float(dev[ends].max())
    return out


# ----------------------------------------------------------------------------------------------------------
# tidy table over participants x scenarios


@dataclass(frozen=True)
class ScenarioRun:
    """One simulated cycle of one participant under one scenario.

    Attributes:
        participant_id: e.g. ``"P01"``.
        scenario: scenario id, e.g. ``"weakness_20"``; the baseline is named by ``outcomes_table``.
        family: impairment family (``"weakness"``, ``"coactivation"``, ``"spasticity"``, ``"tremor"``) or
            ``"baseline"`` for the healthy condition.
        sim: the simulation table.
        tremor_windows_pct: tremor phase windows (%), or ``None``.
        tremor_frequency_hz: configured tremor frequency (Hz), or ``None``.
    """

    participant_id: str
    scenario: str
    family: str
    sim: pd.DataFrame
    tremor_windows_pct: tuple[tuple[float, float], ...] | None = None
    tremor_frequency_hz: float | None = None


#: Column order of the tidy outcomes table.
OUTCOME_COLUMNS: tuple[str, ...] = (
    "participant_id",
    "family",
    "scenario",
    "measure",
    "value",
    "baseline_value",
    "difference",
    "ratio",
)


def outcomes_table(
    runs: Iterable[ScenarioRun],
    *,
    params: OutcomeParams,
    baseline_scenario: str = "healthy",
    n_points: int = 101,
) -> pd.DataFrame:
    """Tidy outcomes of every participant x scenario, relative to the participant's own baseline.

    Args:
        runs: the simulated cycles; every participant must have exactly one run named ``baseline_scenario``
            and no scenario twice.
        params: :class:`OutcomeParams`.
        baseline_scenario: scenario id of the healthy baseline (§2.5: all outcomes relative to it).
        n_points: phase points for the waveform similarity.

    Returns:
        Long table with columns :data:`OUTCOME_COLUMNS`: one row per participant x scenario x measure;
        ``baseline_value`` is the same measure of the participant's baseline, ``difference = value -
        baseline_value`` and ``ratio = value / baseline_value`` (NaN when the baseline value is 0 or NaN).
        The similarity measures (:func:`similarity_to_baseline`) have no baseline columns. Rows are ordered
        by participant (sorted) then scenario in input order then measure in definition order, so equal
        inputs give identical tables. Not-applicable measures (tremor measures without tremor) are NaN,
        never dropped.

    Raises:
        ValueError: duplicate participant/scenario, or a participant without a baseline.
    """
    runs = list(runs)
    seen: dict[tuple[str, str], ScenarioRun] = {}
    scenario_order: list[str] = []
    for run in runs:
        key = (run.participant_id, run.scenario)
        if key in seen:
            raise ValueError(f"outcomes_table: duplicate run for participant {key[0]!r}, scenario {key[1]!r}")
        seen[key] = run
        if run.scenario not in scenario_order:
            scenario_order.append(run.scenario)
    participants = sorted({p for p, _ in seen})
    for p in participants:
        if (p, baseline_scenario) not in seen:
            raise ValueError(f"outcomes_table: participant {p!r} has no baseline run {baseline_scenario!r}")
    rows: list[dict[str, object]] = []
    for p in participants:
        base_run = seen[(p, baseline_scenario)]
        base = cycle_outcomes(
            base_run.sim,
            tremor_windows_pct=base_run.tremor_windows_pct,
            tremor_frequency_hz=base_run.tremor_frequency_hz,
            params=params,
            name=f"{p}/{baseline_scenario}",
        )
        for scenario in scenario_order:
            if (p, scenario) not in seen:
                continue
            run = seen[(p, scenario)]
            name = f"{p}/{scenario}"
            values = (
                base
                if scenario == baseline_scenario
                else cycle_outcomes(
                    run.sim,
                    tremor_windows_pct=run.tremor_windows_pct,
                    tremor_frequency_hz=run.tremor_frequency_hz,
                    params=params,
                    name=name,
                )
            )
            # Similarity measures compare with the baseline already: no baseline value, difference or ratio.
            sim_values = similarity_to_baseline(run.sim, base_run.sim, n_points=n_points, name=name)
            measures = [(m, v, base[m]) for m, v in values.items()]
            measures += [(m, v, float("nan")) for m, v in sim_values.items()]
            for measure, value, b in measures:
                rows.append(
                    {
                        "participant_id": p,
                        "family": run.family,
                        "scenario": scenario,
                        "measure": measure,
                        "value": value,
                        "baseline_value": b,
                        "difference": value - b,
                        "ratio": value / b if (b != 0 and math.isfinite(b)) else float("nan"),
                    }
                )
    table = pd.DataFrame(rows, columns=list(OUTCOME_COLUMNS))
    for c in ("value", "baseline_value", "difference", "ratio"):
        table[c] = table[c].astype("float64")
    return table


def outcomes_wide(outcomes: pd.DataFrame) -> pd.DataFrame:
    """Pivot the tidy outcomes table to one row per participant x scenario, one column per measure.

    Args:
        outcomes: output of :func:`outcomes_table`.

    Returns:
        Table with ``participant_id, family, scenario`` then the measures (``value`` only), in the row and
        measure order of the input.
    """
    missing = [c for c in ("participant_id", "family", "scenario", "measure", "value") if c not in outcomes]
    if missing:
        raise ValueError(f"outcomes table: missing column(s) {missing}")
    keys = ["participant_id", "family", "scenario"]
    measures = list(dict.fromkeys(outcomes["measure"]))
    if outcomes.duplicated(keys + ["measure"]).any():
        raise ValueError("outcomes table: a participant/family/scenario/measure occurs more than once")
    order = outcomes[keys].drop_duplicates()
    wide = outcomes.pivot(index=keys, columns="measure", values="value").reindex(columns=measures)
    wide = wide.reindex(pd.MultiIndex.from_frame(order)).reset_index()
    wide.columns.name = None
    return wide
