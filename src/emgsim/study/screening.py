"""Dataset screening and selection of the representative dataset (paper §3.1, second and third paragraphs).

The paper screened every participant's EMG "using predefined technical criteria" (stable baseline after
detrending, no saturation or excessive motion artefacts, consistent activation timing, consistent elbow-angle
trajectories, stable forward dynamics) and simulated a "technically stable and typical" dataset, explicitly
not the best one. This module makes each criterion an explicit, configurable number.

Criteria (family: value, and when it passes):

- baseline: ``baseline_drift_ratio``, RMS of the slow baseline (linearly detrended raw EMG, low-passed) in the
  rest segments / RMS of the band-passed EMG in the cycles; passes if <= max.
- saturation: ``saturation_fraction``, share of samples in runs (>= ``min_run_samples``) at the trial's
  extreme values (flat tops, clipping); <= max. ``angle_saturation_fraction``: the same measure of the
  recorded goniometer angle (a goniometer pinned at its ADC rail), same threshold.
- outlier: ``outlier_ratio``, largest distance of a raw EMG sample from the trial's median in robust SDs
  (1.4826 x MAD, :func:`emgsim.emg.quality.outlier_ratio`): a spike or glitch far above the trial's own
  scale that the reader's plausibility limit (``io.emg_plausible_max_mv``) lets through; <= max. It gates but
  does not rank (:data:`UNRANKED_CRITERIA`).
- motion_artefact: ``low_freq_power_frac``, share of raw-signal power in ``motion_band_hz`` (below 20 Hz);
  <= max.
- mains: ``mains_power_frac``, power of the 50/60 Hz lines and harmonics above the local spectral floor /
  power in the EMG band; <= max.
- snr: ``snr_db``, 20 log10(active RMS / rest RMS) of the band-passed EMG; >= min. ``not_evaluated`` when
  the rest is too short (``rest_required_s``; then also ``baseline_drift_ratio``) or not quiet (muscle
  activity at rest: the arm holds a load), see :func:`rest_shortage` and :func:`loaded_rest`.
- timing: ``onset_jitter_pct``, ``offset_jitter_pct``, SD across cycles of the main burst's onset / offset
  (% cycle); <= max.
- movement: ``angle_corr_min``, lowest correlation of a cycle's time-normalised angle with the trial's mean
  trajectory (>= min); ``duration_cv``, coefficient of variation of the cycle durations (<= max);
  ``implausible_cycle_frac``, share of the trial's cycles flagged implausible in ``cycles.tsv`` (duration
  outside ``segmentation.cycle_duration_s`` or off the trial median by more than
  ``segmentation.max_cycle_deviation``, :func:`emgsim.emg.preprocess.flag_implausible_cycles`) (<= max).
- dynamic_consistency: ``moment_corr``, per participant the median over its cycles of the Pearson r between
  the moment inverse dynamics requires along the recorded angle and the moment the normalised EMG would
  produce along it (paper mapping; measured by :func:`emgsim.study.consistency.cycle_correlations`, assessed
  by :func:`check_dynamic_consistency`); >= min. Our criterion, after §3.1's "smooth, physiologically
  plausible forward dynamic behaviour": EMG and angle must come from the same movement.
- forward_dynamics: ``fd_*``, baseline simulation: integrator success, angle within the joint range, share of
  time pinned at a limit (see :func:`check_forward_dynamics`).

Each criterion is computed per trial (and per muscle where it applies). A dataset (participant) passes when
no criterion fails; a criterion that could not be evaluated (``not_evaluated``, e.g. the forward-dynamics
check before a simulation exists) is never counted as passed and is reported as such; one that does not apply
to the data (``not_applicable``: a muscle or the angle not recorded) neither passes nor fails and says why in
its note. The representative is the passing participant closest to the cohort median of the per-participant
screening metrics (robust z-scores; dynamic consistency gates but does not rank, see
:data:`UNRANKED_CRITERIA`), i.e. the typical dataset rather than the best one; a participant whose angle does
not move (or was not recorded) is left out of that choice when another candidate's angle moves, and ties are
broken by a fixed rule (:func:`select_representative`). Implausible cycles are never the typical cycle.

The metrics themselves are pure signal functions in :mod:`emgsim.emg.quality`; the reader-facing outputs
(``selection.md``, the heat map) are in :mod:`emgsim.report.screening`.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Literal

import numpy as np
import pandas as pd

from emgsim.datafiles import write_tsv
from emgsim.emg.preprocess import FilterSpec, band_pass, linear_envelope
from emgsim.emg.quality import (
    angle_correlation_min,
    baseline_drift_ratio,
    cycle_trajectories,
    duration_cv,
    low_frequency_power_fraction,
    mains_power_fraction,
    median_frequency_hz,
    outlier_ratio,
    rest_level_fraction,
    saturation_fraction,
    saturation_fraction_within,
    segment_masks,
    snr_db,
    timing_jitter_pct,
)
from emgsim.errors import ConfigError, EmgsimError

Direction = Literal["max", "min"]
Status = Literal["pass", "fail", "not_evaluated", "not_applicable"]

#: Columns of ``screening.tsv`` (one row per participant x trial x criterion (x muscle)).
TABLE_COLUMNS: tuple[str, ...] = (
    "participant_id",
    "trial",
    "muscle",
    "family",
    "criterion",
    "value",
    "unit",
    "threshold",
    "direction",
    "margin",
    "status",
    "note",
)
#: Columns of ``screening_metrics.tsv`` (one row per trial x per-trial criterion (x muscle)), written by each
#: participant's preprocessing job: the measured values before any threshold. ``status`` is ``measured``,
#: ``not_applicable`` (muscle or angle not recorded) or ``not_evaluated`` (the data do not allow a meaningful
#: value, e.g. no quiet rest for the SNR; the note says why).
METRIC_COLUMNS: tuple[str, ...] = (
    "participant_id",
    "trial",
    "muscle",
    "criterion",
    "value",
    "status",
    "note",
)
#: Float format of ``screening_metrics.tsv``: 17 significant digits give back every float64 exactly.
METRIC_FLOAT_FORMAT = "%.17g"
#: The per-muscle criteria measured on the raw EMG signal.
SIGNAL_CRITERIA: tuple[str, ...] = (
    "baseline_drift_ratio",
    "saturation_fraction",
    "outlier_ratio",
    "low_freq_power_frac",
    "mains_power_frac",
    "snr_db",
    "onset_jitter_pct",
    "offset_jitter_pct",
)
#: :class:`ScreeningSpec` fields the measured values depend on; the other fields are thresholds (and the
#: forward-dynamics check), applied by the cohort-wide screening without re-measuring.
MEASUREMENT_FIELDS: tuple[str, ...] = (
    "rest_guard_s",
    "rest_required_s",
    "loaded_rest_level_frac",
    "loaded_rest_mdf_tolerance",
    "baseline_lowpass_hz",
    "saturation_tolerance_frac",
    "saturation_min_run_samples",
    "angle_min_flat_s",
    "motion_band_hz",
    "mains_hz",
    "mains_halfwidth_hz",
    "mains_floor_hz",
    "spectral_segment_s",
    "burst_threshold_frac",
    "burst_pre_onset_s",
    "n_phase_points",
)
#: Columns of ``selected_cycles.tsv`` (docs/DESIGN.md).
SELECTED_CYCLE_COLUMNS: tuple[str, ...] = (
    "participant_id",
    "trial",
    "cycle",
    "initial_angle_deg",
    "distance_to_median",
    "initial_angle_source",
)
#: Value of the ``trial`` column of participant-level rows (the dynamic-consistency and forward-dynamics
#: checks).
ALL_TRIALS = "*"


class ScreeningError(EmgsimError):
    """Screening cannot select a dataset (none passes every criterion and flagged data are not allowed)."""


@dataclass(frozen=True)
class ScreeningSpec:
    """Thresholds and parameters of the screening (``config['screening']``; paper §3.1, values our choice).

    Attributes:
        rest_guard_s: samples closer than this to a cycle are neither rest nor active (s); bursts start before
            movement onset (electromechanical delay) and artefacts follow reversals.
        rest_required_s: the rest-based criteria (baseline, SNR) need at least this much rest (s); with less
            they are ``not_evaluated``.
        baseline_lowpass_hz: cut-off of the zero-lag low-pass that extracts the slow baseline (Hz).
        max_baseline_drift_ratio: maximum rest-baseline RMS / active band-passed RMS (-).
        saturation_tolerance_frac: a sample is "at" an extreme if within this fraction of the trial's range of
            the maximum or minimum (-).
        saturation_min_run_samples: a flat top is a run of at least this many such samples (samples).
        angle_min_flat_s: the goniometer's flat top: a run inside the movement cycles, at the cycles'
            maximum or minimum angle, lasting at least this long (s). The smooth crest of a flexion lasts far
            less within the tolerance, and the arm resting between cycles is not a flat top.
        max_saturation_fraction: maximum share of samples in flat-top runs (-).
        max_outlier_ratio: maximum distance of an EMG sample from the trial's median, in robust SDs (-).
        motion_band_hz: band of motion artefacts (Hz); the lower edge excludes the drift of the baseline
            criterion, the upper edge is the band-pass lower cut-off (paper §2.2: 20 Hz).
        max_low_freq_power_frac: maximum share of the raw power (from ``motion_band_hz[0]`` to Nyquist) in the
            motion band (-).
        mains_hz: candidate mains frequencies (Hz); the worse one is reported.
        mains_halfwidth_hz: half width of each mains line band (Hz).
        mains_floor_hz: the local spectral floor of a line at ``f`` is the median PSD over
            ``f +- [floor_lo, floor_hi]`` (Hz).
        max_mains_power_frac: maximum mains power above the floor / power in the EMG band (-).
        spectral_segment_s: Welch segment length of the spectral criteria (s).
        min_snr_db: minimum active/rest RMS ratio of the band-passed EMG (dB).
        loaded_rest_level_frac: the rest is not quiet (the SNR is ``not_evaluated``) when the median rest
            envelope exceeds this share of the trial's envelope peak (-) ...
        loaded_rest_mdf_tolerance: ... and the rest EMG's median frequency is within this relative distance of
            the active EMG's (muscle activity, not sensor noise) (-).
        burst_threshold_frac: burst onset/offset where the cycle's envelope crosses this fraction of its
            range.
        burst_pre_onset_s: the burst window starts this long before movement onset (s).
        max_jitter_pct: maximum SD of burst onset and offset across cycles (% of the cycle).
        n_phase_points: points of the time-normalised cycle (0-100 %).
        min_angle_correlation: minimum cycle-to-mean angle correlation (-).
        max_duration_cv: maximum coefficient of variation of cycle durations (-).
        max_implausible_cycle_frac: maximum share of a trial's cycles flagged implausible (-).
        min_moment_correlation: minimum median over cycles of the dynamic-consistency correlation (-).
        joint_range_deg: elbow joint range of the model (deg), for the forward-dynamics check.
        pin_tolerance_deg: angle within this of a limit counts as pinned (deg).
        max_pinned_fraction: maximum share of simulated time pinned at a limit (-).
    """

    rest_guard_s: float
    rest_required_s: float
    baseline_lowpass_hz: float
    max_baseline_drift_ratio: float
    saturation_tolerance_frac: float
    saturation_min_run_samples: int
    angle_min_flat_s: float
    max_saturation_fraction: float
    max_outlier_ratio: float
    motion_band_hz: tuple[float, float]
    max_low_freq_power_frac: float
    mains_hz: tuple[float, ...]
    mains_halfwidth_hz: float
    mains_floor_hz: tuple[float, float]
    max_mains_power_frac: float
    spectral_segment_s: float
    min_snr_db: float
    loaded_rest_level_frac: float
    loaded_rest_mdf_tolerance: float
    burst_threshold_frac: float
    burst_pre_onset_s: float
    max_jitter_pct: float
    n_phase_points: int
    min_angle_correlation: float
    max_duration_cv: float
    max_implausible_cycle_frac: float
    min_moment_correlation: float
    joint_range_deg: tuple[float, float] | None
    pin_tolerance_deg: float
    max_pinned_fraction: float

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if value is None and f.name == "joint_range_deg":
                continue
            items = value if isinstance(value, tuple) else (value,)
            if not all(isinstance(v, int | float) and math.isfinite(v) for v in items):
                raise ConfigError(f"screening.{f.name}: expected finite numbers, got {value!r}")
        positive = (
            "max_outlier_ratio",
            "rest_guard_s",
            "rest_required_s",
            "baseline_lowpass_hz",
            "spectral_segment_s",
            "mains_halfwidth_hz",
            "loaded_rest_mdf_tolerance",
        )
        non_negative = ("burst_pre_onset_s",)
        for name in positive:
            if getattr(self, name) <= 0:
                raise ConfigError(f"screening.{name}: expected a positive value, got {getattr(self, name)!r}")
        for name in non_negative:
            if getattr(self, name) < 0:
                raise ConfigError(f"screening.{name}: expected a value >= 0, got {getattr(self, name)!r}")
        lo, hi = self.motion_band_hz
        if not 0 < lo < hi:
            raise ConfigError(f"screening.motion_band_hz: expected 0 < low < high, got {self.motion_band_hz}")
        if not 0 < self.mains_floor_hz[0] < self.mains_floor_hz[1]:
            raise ConfigError(
                f"screening.mains_floor_hz: expected 0 < inner < outer, got {self.mains_floor_hz}"
            )
        if self.mains_floor_hz[0] <= self.mains_halfwidth_hz:
            raise ConfigError(
                "screening.mains_floor_hz: the floor must lie outside the line band (halfwidth)"
            )
        if not 0 < self.burst_threshold_frac < 1:
            raise ConfigError(
                f"screening.burst_threshold_frac: expected a value in (0, 1), got {self.burst_threshold_frac}"
            )
        if not 0 < self.loaded_rest_level_frac <= 1:
            raise ConfigError(
                "screening.loaded_rest_level_frac: expected a value in (0, 1], got "
                f"{self.loaded_rest_level_frac}"
            )
        if not 0 <= self.max_implausible_cycle_frac <= 1:
            raise ConfigError(
                "screening.max_implausible_cycle_frac: expected a value in [0, 1], got "
                f"{self.max_implausible_cycle_frac}"
            )
        if self.saturation_min_run_samples < 2:
            raise ConfigError("screening.saturation_min_run_samples: a flat run needs at least 2 samples")
        if self.n_phase_points < 3:
            raise ConfigError("screening.n_phase_points: expected at least 3")
        if not -1.0 <= self.min_moment_correlation <= 1.0:
            raise ConfigError(
                "screening.consistency.min_moment_correlation: expected a value in [-1, 1], got "
                f"{self.min_moment_correlation}"
            )
        if self.joint_range_deg is not None and not self.joint_range_deg[0] < self.joint_range_deg[1]:
            raise ConfigError(
                f"screening.joint_range_deg: expected [lower, upper], got {self.joint_range_deg}"
            )


# name -> (family, unit, direction, ScreeningSpec threshold field, margin scale: None = |threshold|,
# "headroom" = 1 - threshold (a correlation's distance to perfect), or a number)
CRITERIA: dict[str, tuple[str, str, Direction, str, float | str | None]] = {
    "baseline_drift_ratio": ("baseline", "-", "max", "max_baseline_drift_ratio", None),
    "saturation_fraction": ("saturation", "-", "max", "max_saturation_fraction", None),
    "angle_saturation_fraction": ("saturation", "-", "max", "max_saturation_fraction", None),
    "outlier_ratio": ("outlier", "robust SD", "max", "max_outlier_ratio", None),
    "low_freq_power_frac": ("motion_artefact", "-", "max", "max_low_freq_power_frac", None),
    "mains_power_frac": ("mains", "-", "max", "max_mains_power_frac", None),
    "snr_db": ("snr", "dB", "min", "min_snr_db", None),
    "onset_jitter_pct": ("timing", "% cycle", "max", "max_jitter_pct", None),
    "offset_jitter_pct": ("timing", "% cycle", "max", "max_jitter_pct", None),
    "angle_corr_min": ("movement", "-", "min", "min_angle_correlation", "headroom"),
    "duration_cv": ("movement", "-", "max", "max_duration_cv", None),
    # with the default threshold 0 the margin falls back to units of 1 (see margin)
    "implausible_cycle_frac": ("movement", "-", "max", "max_implausible_cycle_frac", None),
    "moment_corr": ("dynamic_consistency", "-", "min", "min_moment_correlation", "headroom"),
    "fd_integrator_success": ("forward_dynamics", "-", "min", "", 1.0),
    "fd_range_excess_deg": ("forward_dynamics", "deg", "max", "", 1.0),
    "fd_pinned_fraction": ("forward_dynamics", "-", "max", "max_pinned_fraction", None),
}
#: Families in reporting order.
FAMILIES: tuple[str, ...] = (
    "baseline",
    "saturation",
    "outlier",
    "motion_artefact",
    "mains",
    "snr",
    "timing",
    "movement",
    "dynamic_consistency",
    "forward_dynamics",
)


def spec_from_config(
    screening: Mapping[str, Any], *, joint_range_deg: Sequence[float] | None
) -> ScreeningSpec:
    """The :class:`ScreeningSpec` of the complete ``screening`` block (:func:`emgsim.config.config_block`).

    ``joint_range_deg`` is the model's elbow range (``config/model.yaml`` ``elbow.range_deg``), the one home
    of the joint range, which the forward-dynamics criterion checks the baseline against; ``None`` where only
    the per-trial signal criteria are measured (the preprocess jobs).

    Raises:
        ConfigError: an unknown key, or a value the spec rejects.
    """
    flat: dict[str, Any] = {"joint_range_deg": None if joint_range_deg is None else tuple(joint_range_deg)}
    for key, value in screening.items():
        if key in ("representative", "allow_flagged"):
            continue
        if isinstance(value, Mapping):
            for sub, v in value.items():
                flat[sub] = v
        else:
            flat[key] = value
    known = {f.name: f for f in fields(ScreeningSpec)}
    unknown = sorted(set(flat) - set(known))
    if unknown:
        raise ConfigError(f"screening: unknown key(s) {', '.join(unknown)}; expected some of {sorted(known)}")
    missing = sorted(set(known) - set(flat))
    if missing:
        raise ConfigError(f"screening: missing key(s) {', '.join(missing)} (use emgsim.config.config_block)")
    kwargs = {k: (tuple(float(x) for x in v) if isinstance(v, list | tuple) else v) for k, v in flat.items()}
    return ScreeningSpec(**kwargs)


def measurement_settings(screening: Mapping[str, Any]) -> dict[str, Any]:
    """The :data:`MEASUREMENT_FIELDS` of ``config['screening']`` (a parameter of the preprocessing rule:
    editing one re-measures, editing a threshold only re-runs the cohort-wide screening).

    Raises:
        ConfigError: as :func:`spec_from_config`.
    """
    spec = spec_from_config(screening, joint_range_deg=None)
    return {name: getattr(spec, name) for name in MEASUREMENT_FIELDS}


# ---------------------------------------------------------------------------------------------------------
# Forward-dynamics criterion (participant level; the hook for emgsim.biomech.simulate)
# ---------------------------------------------------------------------------------------------------------
@dataclass(frozen=True)
class CriterionValue:
    """One evaluated criterion: its name, value, status and an explanatory note."""

    criterion: str
    value: float
    status: Status
    note: str = ""


def check_forward_dynamics(
    simulation: pd.DataFrame | None,
    *,
    joint_range_deg: tuple[float, float],
    pin_tolerance_deg: float,
    max_pinned_fraction: float,
    error: str | None = None,
) -> list[CriterionValue]:
    """The forward-dynamics stability criterion on the healthy baseline simulation (paper §3.1).

    Args:
        simulation: the simulation table (docs/DESIGN.md: ``time_s, angle_deg, ...``), or ``None`` if there is
            none (no simulation run yet, or it failed: then give ``error``).
        joint_range_deg: ``(lower, upper)`` elbow joint range of the model (deg).
        pin_tolerance_deg: an angle within this of a limit counts as pinned there (deg).
        max_pinned_fraction: maximum share of simulated time pinned at a limit (-).
        error: the integrator's error message if the simulation failed.

    Returns:
        Three values: ``fd_integrator_success`` (1/0), ``fd_range_excess_deg`` (largest excursion beyond the
        joint range, 0 inside it) and ``fd_pinned_fraction`` (time-weighted). Without a table and without an
        error all three are ``not_evaluated``, never passed.
    """
    names = ("fd_integrator_success", "fd_range_excess_deg", "fd_pinned_fraction")
    if simulation is None and error is None:
        return [
            CriterionValue(n, math.nan, "not_evaluated", "no baseline simulation available") for n in names
        ]
    problem = error
    if problem is None and simulation is not None:
        missing = [c for c in ("time_s", "angle_deg") if c not in simulation.columns]
        if missing:
            problem = f"simulation table lacks column(s) {', '.join(missing)}"
        elif len(simulation) < 2:
            problem = "simulation table has fewer than 2 rows"
        else:
            t = simulation["time_s"].to_numpy(dtype=float)
            q = simulation["angle_deg"].to_numpy(dtype=float)
            if not (np.all(np.isfinite(t)) and np.all(np.isfinite(q))):
                problem = "non-finite time or angle in the simulation table"
            elif not np.all(np.diff(t) > 0):
                problem = "simulation time is not strictly increasing"
    if problem is not None:
        return [
            CriterionValue(names[0], 0.0, "fail", problem),
            CriterionValue(names[1], math.nan, "fail", "integrator failed"),
            CriterionValue(names[2], math.nan, "fail", "integrator failed"),
        ]
    lo, hi = joint_range_deg
    excess = float(max(0.0, lo - float(q.min()), float(q.max()) - hi))
    pinned = (q <= lo + pin_tolerance_deg) | (q >= hi - pin_tolerance_deg)
    # time-weighted: each interval counts as pinned by the mean of its end points' states
    weights = np.diff(t)
    frac = float(np.sum(weights * 0.5 * (pinned[:-1].astype(float) + pinned[1:])) / (t[-1] - t[0]))
    return [
        CriterionValue(names[0], 1.0, "pass"),
        CriterionValue(names[1], excess, "pass" if excess <= 0.0 else "fail"),
        CriterionValue(names[2], frac, "pass" if frac <= max_pinned_fraction else "fail"),
    ]


# ---------------------------------------------------------------------------------------------------------
# Dynamic-consistency criterion (participant level; the values come from emgsim.study.consistency)
# ---------------------------------------------------------------------------------------------------------
#: Columns of the per-cycle correlations :func:`check_dynamic_consistency` assesses.
MOMENT_CORRELATION_COLUMNS: tuple[str, ...] = ("trial", "cycle", "moment_corr")


def check_dynamic_consistency(
    correlations: pd.DataFrame | None,
    *,
    min_moment_correlation: float,
    not_applicable: str | None = None,
) -> CriterionValue:
    """The dynamic-consistency criterion ``moment_corr`` of one participant: the median over its cycles.

    Args:
        correlations: one row per cycle (:data:`MOMENT_CORRELATION_COLUMNS`), the Pearson r between the
            moment inverse dynamics requires along the recorded angle and the moment the normalised EMG
            would produce along it (:func:`emgsim.study.consistency.cycle_correlations`); ``None`` when it
            was not computed.
        min_moment_correlation: the threshold (-); the median passes at or above it.
        not_applicable: why the criterion cannot be computed on these data (no elbow angle recorded);
            ``correlations`` is then ignored.

    Returns:
        ``moment_corr``: the median over the cycles with a defined r, and a note with the number of cycles,
        their range, how many lie below the threshold and the lowest cycle. ``not_applicable`` (with the
        given note), or ``not_evaluated`` without correlations; never passed. No cycle with a defined r
        (constant moments) fails.

    Example:
        >>> r = pd.DataFrame({"trial": "t1", "cycle": [1, 2, 3], "moment_corr": [0.9, 0.95, 0.2]})
        >>> cv = check_dynamic_consistency(r, min_moment_correlation=0.5)
        >>> cv.value, cv.status
        (0.9, 'pass')
        >>> cv.note
        'median over 3 of 3 cycles; per cycle 0.2 to 0.95, 1 below 0.5 (lowest: t1 cycle 3)'
        >>> check_dynamic_consistency(None, min_moment_correlation=0.5, not_applicable="no angle").status
        'not_applicable'
    """
    name = "moment_corr"
    if not_applicable is not None:
        return CriterionValue(name, math.nan, "not_applicable", not_applicable)
    if correlations is None:
        return CriterionValue(
            name,
            math.nan,
            "not_evaluated",
            "no per-cycle correlations available (computed from the activations and the model)",
        )
    values = correlations["moment_corr"].to_numpy(dtype=float)
    finite = np.isfinite(values)
    if not finite.any():
        return CriterionValue(
            name,
            math.nan,
            "fail",
            f"no cycle of {values.size} with a defined correlation (constant moment; counted as a failure)",
        )
    median = float(np.median(values[finite]))
    lowest = correlations.iloc[int(np.nanargmin(values))]
    below = int(np.sum(values[finite] < min_moment_correlation))
    note = (
        f"median over {int(finite.sum())} of {values.size} cycles; per cycle {np.min(values[finite]):.3g} to "
        f"{np.max(values[finite]):.3g}, {below} below {min_moment_correlation:g} "
        f"(lowest: {lowest['trial']} cycle {int(lowest['cycle'])})"
    )
    return CriterionValue(name, median, "pass" if median >= min_moment_correlation else "fail", note)


# ---------------------------------------------------------------------------------------------------------
# Assembling the table
# ---------------------------------------------------------------------------------------------------------
def _threshold(spec: ScreeningSpec, criterion: str) -> float:
    field_name = CRITERIA[criterion][3]
    if criterion == "fd_integrator_success":
        return 1.0
    if criterion == "fd_range_excess_deg":
        return 0.0
    return float(getattr(spec, field_name))


def margin(value: float, *, threshold: float, direction: Direction, scale: float | None) -> float:
    """Signed distance to the threshold in units of ``scale`` (default ``|threshold|``); > 0 passes.

    >>> margin(0.1, threshold=0.2, direction="max", scale=None)
    0.5
    >>> round(margin(0.9, threshold=0.95, direction="min", scale=0.05), 12)
    -1.0
    """
    if not math.isfinite(value):
        return math.nan
    s = scale if scale is not None else abs(threshold)
    s = s if s > 0 else 1.0
    return (threshold - value) / s if direction == "max" else (value - threshold) / s


def _row(
    spec: ScreeningSpec,
    *,
    participant: str,
    trial: str,
    muscle: str,
    criterion: str,
    value: float,
    note: str = "",
    status: Status | None = None,
) -> dict[str, Any]:
    family, unit, direction, _, scale_spec = CRITERIA[criterion]
    threshold = _threshold(spec, criterion)
    scale = (1.0 - threshold) if scale_spec == "headroom" else scale_spec
    m = margin(value, threshold=threshold, direction=direction, scale=scale)
    if status is None:
        if math.isfinite(m):
            status = "pass" if m >= 0 else "fail"
        else:
            status = "fail"
            note = note or "could not be evaluated on this data (counted as a failure)"
    return {
        "participant_id": participant,
        "trial": trial,
        "muscle": muscle,
        "family": family,
        "criterion": criterion,
        "value": float(value),
        "unit": unit,
        "threshold": threshold,
        "direction": direction,
        "margin": m,
        "status": status,
        "note": note,
    }


def rest_shortage(rest: np.ndarray, *, sampling_rate_hz: float, spec: ScreeningSpec) -> str | None:
    """Why a trial's rest is too short for the rest-based criteria (baseline, SNR), or ``None``.

    Rest is every sample farther than ``rest_guard_s`` from every cycle; with less than ``rest_required_s``
    of it (e.g. cycles that cover the trial) there is nothing to compare the movement with.
    """
    rest_s = float(np.sum(rest)) / sampling_rate_hz
    if rest_s >= spec.rest_required_s:
        return None
    return (
        f"not evaluable: {rest_s:.3g} s of rest (samples farther than {spec.rest_guard_s:g} s from every "
        f"cycle), {spec.rest_required_s:g} s required"
    )


def loaded_rest(
    emg_mv: np.ndarray,
    envelope: np.ndarray,
    *,
    active: np.ndarray,
    rest: np.ndarray,
    sampling_rate_hz: float,
    spec: ScreeningSpec,
    filters: FilterSpec,
) -> str | None:
    """Why one channel's rest is not quiet (muscle activity at rest: the arm holds a load), or ``None``.

    The rest is not quiet when both hold:

    - level: the median rest envelope exceeds ``loaded_rest_level_frac`` of the trial's envelope peak
      (:func:`emgsim.emg.quality.rest_level_fraction`);
    - source: the median frequency of the band-passed rest EMG is within ``loaded_rest_mdf_tolerance``
      (relative) of the active EMG's: the rest holds muscle activity, not sensor noise (broadband) or hum
      (50/60 Hz lines), which the SNR exists to catch and which therefore still fail it.

    Then the active/rest ratio measures the load, not the noise, and the SNR is not evaluable.
    """
    from scipy import signal  # imported here: the Snakefile imports this module (issue 17)

    level = rest_level_fraction(envelope, rest=rest)
    if not (math.isfinite(level) and level > spec.loaded_rest_level_frac):
        return None
    emg = band_pass(
        signal.detrend(np.asarray(emg_mv, dtype=float)), sampling_rate_hz=sampling_rate_hz, spec=filters
    )
    band = (filters.bandpass_low_hz, filters.bandpass_high_hz)
    f_rest, f_active = (
        median_frequency_hz(
            emg[mask], sampling_rate_hz=sampling_rate_hz, band_hz=band, segment_s=spec.spectral_segment_s
        )
        for mask in (rest, active)
    )
    if not (math.isfinite(f_rest) and math.isfinite(f_active) and f_active > 0):
        return None
    if abs(f_rest / f_active - 1.0) > spec.loaded_rest_mdf_tolerance:
        return None
    return (
        f"not evaluable: rest not quiet, median rest envelope {100 * level:.0f} % of the trial's peak "
        f"(> {100 * spec.loaded_rest_level_frac:g} %) with the active EMG's spectrum (median frequency "
        f"{f_rest:.0f} Hz at rest, {f_active:.0f} Hz active): muscle activity at rest (a held load?)"
    )


def implausible_cycles_note(cycles: pd.DataFrame, *, limit: int = 5) -> str:
    """The note of ``implausible_cycle_frac``: how many cycles are implausible, which ones and why."""
    bad = cycles[~cycles["plausible"].astype(bool)]
    n, n_bad = len(cycles), len(bad)
    if n_bad == 0:
        return ""
    listed = "; ".join(f"cycle {int(c.cycle)}: {c.implausible_reason}" for c in bad.head(limit).itertuples())
    more = f"; and {n_bad - limit} more (cycles.tsv)" if n_bad > limit else ""
    head = (
        f"no plausible cycle: all {n} cycles implausible"
        if n_bad == n
        else f"{n_bad} of {n} cycles implausible (not eligible as the typical cycle)"
    )
    return f"{head}: {listed}{more}"


def _metric(
    recording: Any, *, muscle: str, criterion: str, value: float, note: str = "", status: str = "measured"
) -> dict[str, Any]:
    """One row of ``screening_metrics.tsv``."""
    return {
        "participant_id": recording.participant_id,
        "trial": recording.trial,
        "muscle": muscle,
        "criterion": criterion,
        "value": float(value),
        "status": status,
        "note": note,
    }


def measure_trial(
    recording: Any,
    activations: pd.DataFrame,
    cycles: pd.DataFrame,
    *,
    spec: ScreeningSpec,
    filters: FilterSpec,
    muscles: Sequence[str],
) -> list[dict[str, Any]]:
    """The measured value of every per-trial criterion of one recording (rows of ``screening_metrics.tsv``).

    Uses only the :data:`MEASUREMENT_FIELDS` of ``spec``; the thresholds are applied by
    :func:`assess_metrics`.

    Args:
        recording: an :class:`emgsim.emg.readers.Recording` (raw EMG in mV, angle, sampling rate).
        activations: this trial's rows of ``activations.parquet``.
        cycles: this trial's rows of ``cycles.tsv``.
        spec: screening parameters.
        filters: the preprocessing filters (the band-pass defines the EMG band).
        muscles: model muscles; those the participant did not record get ``not_applicable`` rows.
    """
    fs = float(recording.sampling_rate_hz)
    rows: list[dict[str, Any]] = []
    missing = [c for c in ("plausible", "implausible_reason") if c not in cycles.columns]
    if missing:
        raise EmgsimError(
            f"participant {recording.participant_id!r}, trial {recording.trial!r}: the cycles table lacks "
            f"{', '.join(missing)} (rerun preprocessing)"
        )
    active, rest = segment_masks(recording.n_samples, cycles, sampling_rate_hz=fs, guard_s=spec.rest_guard_s)
    short_rest = rest_shortage(rest, sampling_rate_hz=fs, spec=spec)
    for m in muscles:
        if m not in recording.emg_mv:
            rows.extend(
                _metric(
                    recording,
                    muscle=m,
                    criterion=c,
                    value=math.nan,
                    status="not_applicable",
                    note="muscle not recorded",
                )
                for c in SIGNAL_CRITERIA
            )
            continue
        x = np.asarray(recording.emg_mv[m], dtype=float)
        drift = math.nan
        if short_rest is None:
            drift = baseline_drift_ratio(
                x,
                sampling_rate_hz=fs,
                active=active,
                rest=rest,
                lowpass_hz=spec.baseline_lowpass_hz,
                filters=filters,
            )
        saturation = saturation_fraction(
            x, tolerance_frac=spec.saturation_tolerance_frac, min_run_samples=spec.saturation_min_run_samples
        )
        outlier, outlier_at, robust_sd = outlier_ratio(x)
        outlier_note = (
            f"max |x - median| {abs(x[outlier_at] - np.median(x)):.4g} mV at sample {outlier_at} "
            f"({outlier_at / fs:.4g} s); robust SD (1.4826 MAD) {robust_sd:.4g} mV"
        )
        low_freq = low_frequency_power_fraction(
            x, sampling_rate_hz=fs, band_hz=spec.motion_band_hz, segment_s=spec.spectral_segment_s
        )
        mains, f0 = mains_power_fraction(
            x,
            sampling_rate_hz=fs,
            mains_hz=spec.mains_hz,
            emg_band_hz=(filters.bandpass_low_hz, filters.bandpass_high_hz),
            halfwidth_hz=spec.mains_halfwidth_hz,
            floor_hz=spec.mains_floor_hz,
            segment_s=spec.spectral_segment_s,
        )
        envelope = linear_envelope(x, sampling_rate_hz=fs, spec=filters)
        snr_not_evaluable = short_rest or loaded_rest(
            x, envelope, active=active, rest=rest, sampling_rate_hz=fs, spec=spec, filters=filters
        )
        snr = math.nan
        if snr_not_evaluable is None:
            snr = snr_db(x, sampling_rate_hz=fs, active=active, rest=rest, filters=filters)
        on, off, censored = timing_jitter_pct(
            envelope,
            cycles,
            sampling_rate_hz=fs,
            threshold_frac=spec.burst_threshold_frac,
            pre_onset_s=spec.burst_pre_onset_s,
        )
        n_cyc = len(cycles)
        timing_note = "" if n_cyc >= 2 else f"{n_cyc} cycle(s): jitter needs at least 2"
        if censored:
            timing_note = f"{censored} of {n_cyc} cycles: burst above threshold at a window edge (censored)"
        for criterion, value, note, unevaluable in (
            ("baseline_drift_ratio", drift, "", short_rest),
            ("saturation_fraction", saturation, "", None),
            ("outlier_ratio", outlier, outlier_note, None),
            ("low_freq_power_frac", low_freq, "", None),
            ("mains_power_frac", mains, f"worst line {f0:g} Hz", None),
            ("snr_db", snr, "", snr_not_evaluable),
            ("onset_jitter_pct", on, timing_note, None),
            ("offset_jitter_pct", off, timing_note, None),
        ):
            status = "measured" if unevaluable is None else "not_evaluated"
            note = note if unevaluable is None else unevaluable
            rows.append(
                _metric(recording, muscle=m, criterion=criterion, value=value, note=note, status=status)
            )
    if recording.angle_deg is not None:
        angle_saturation = saturation_fraction_within(
            np.asarray(recording.angle_deg, dtype=float),
            active,
            tolerance_frac=spec.saturation_tolerance_frac,
            min_run_samples=max(2, int(round(spec.angle_min_flat_s * fs))),
        )
        rows.append(
            _metric(recording, muscle="", criterion="angle_saturation_fraction", value=angle_saturation)
        )
    else:
        rows.append(
            _metric(
                recording,
                muscle="",
                criterion="angle_saturation_fraction",
                value=math.nan,
                status="not_applicable",
                note="no elbow angle recorded",
            )
        )
    if "angle_deg" in activations.columns:
        traj = cycle_trajectories(activations, "angle_deg", n_points=spec.n_phase_points)
        rows.append(
            _metric(recording, muscle="", criterion="angle_corr_min", value=angle_correlation_min(traj))
        )
    else:
        rows.append(
            _metric(
                recording,
                muscle="",
                criterion="angle_corr_min",
                value=math.nan,
                status="not_applicable",
                note="no elbow angle recorded",
            )
        )
    rows.append(
        _metric(
            recording, muscle="", criterion="duration_cv", value=duration_cv(cycles["duration_s"].to_numpy())
        )
    )
    n_bad = int((~cycles["plausible"].astype(bool)).sum())
    rows.append(
        _metric(
            recording,
            muscle="",
            criterion="implausible_cycle_frac",
            value=n_bad / len(cycles) if len(cycles) else 1.0,
            note=implausible_cycles_note(cycles) if len(cycles) else "no plausible cycle: no cycle detected",
        )
    )
    return rows


def measure_participant(
    recordings: Sequence[Any],
    activations: pd.DataFrame,
    cycles: pd.DataFrame,
    *,
    spec: ScreeningSpec,
    filters: FilterSpec,
    muscles: Sequence[str],
) -> pd.DataFrame:
    """``screening_metrics.tsv`` of one participant: :func:`measure_trial` of every recording, in order.

    Raises:
        EmgsimError: a recording's trial has no rows in the activations or cycles table.
    """
    rows: list[dict[str, Any]] = []
    for rec in recordings:
        act = activations[activations["trial"] == rec.trial]
        cyc = cycles[cycles["trial"] == rec.trial]
        if act.empty or cyc.empty:
            raise EmgsimError(
                f"participant {rec.participant_id!r}, trial {rec.trial!r}: no rows in the preprocessed "
                "activations/cycles (rerun preprocessing)"
            )
        rows.extend(measure_trial(rec, act, cyc, spec=spec, filters=filters, muscles=muscles))
    return pd.DataFrame(rows, columns=list(METRIC_COLUMNS))


def write_metrics(metrics: pd.DataFrame, path: Path | str) -> None:
    """Write ``screening_metrics.tsv`` with 17 significant digits, so :func:`read_metrics` returns the very
    same floats (the screening outputs computed from the file equal those computed in memory)."""
    write_tsv(metrics, path, float_format=METRIC_FLOAT_FORMAT)


def read_metrics(path: Path | str) -> pd.DataFrame:
    """Read ``screening_metrics.tsv`` (see :func:`write_metrics`): exact floats, empty strings kept.

    Raises:
        EmgsimError: the file lacks a column of :data:`METRIC_COLUMNS` (it names the file).
    """
    text_columns = [c for c in METRIC_COLUMNS if c != "value"]
    table = pd.read_csv(
        path,
        sep="\t",
        dtype=dict.fromkeys(text_columns, str),
        keep_default_na=False,
        na_values={"value": [""]},
    )
    missing = [c for c in METRIC_COLUMNS if c not in table.columns]
    if missing:
        raise EmgsimError(f"{path}: missing column(s) {', '.join(missing)} (rerun preprocessing)")
    table["value"] = table["value"].astype(float)
    return table[list(METRIC_COLUMNS)]


def assess_metrics(metrics: pd.DataFrame, *, spec: ScreeningSpec) -> list[dict[str, Any]]:
    """Rows of ``screening.tsv``: every measured value of ``metrics`` against its threshold in ``spec``."""
    return [
        _row(
            spec,
            participant=r.participant_id,
            trial=r.trial,
            muscle=r.muscle,
            criterion=r.criterion,
            value=r.value,
            note=r.note,
            status=None if r.status == "measured" else r.status,
        )
        for r in metrics.itertuples(index=False)
    ]


def screen_trial(
    recording: Any,
    activations: pd.DataFrame,
    cycles: pd.DataFrame,
    *,
    spec: ScreeningSpec,
    filters: FilterSpec,
    muscles: Sequence[str],
) -> list[dict[str, Any]]:
    """All per-trial criteria of one recording (rows of ``screening.tsv``): measured, then assessed."""
    measured = pd.DataFrame(
        measure_trial(recording, activations, cycles, spec=spec, filters=filters, muscles=muscles),
        columns=list(METRIC_COLUMNS),
    )
    return assess_metrics(measured, spec=spec)


def screen_metrics(
    metrics: pd.DataFrame,
    *,
    participant_id: str,
    spec: ScreeningSpec,
    simulation: pd.DataFrame | None = None,
    simulation_error: str | None = None,
    moment_correlations: pd.DataFrame | None = None,
    consistency_not_applicable: str | None = None,
) -> pd.DataFrame:
    """Every criterion of one participant from its ``screening_metrics.tsv``, plus the participant-level rows
    (dynamic consistency, forward dynamics; trial ``*``).

    Args:
        metrics: the participant's measured values (:func:`measure_participant`, :func:`read_metrics`).
        participant_id: the participant (the ``participant_id`` of the participant-level rows).
        spec: thresholds.
        simulation: the healthy baseline simulation table, if one exists.
        simulation_error: the integrator's error if the baseline simulation failed.
        moment_correlations: the per-cycle dynamic-consistency correlations
            (:func:`check_dynamic_consistency`); ``None``: not computed (``not_evaluated``).
        consistency_not_applicable: why dynamic consistency cannot be computed (no angle recorded).
    """
    rows = assess_metrics(metrics, spec=spec)
    if spec.joint_range_deg is None:
        raise ConfigError(
            "screening: the forward-dynamics criterion needs the model's joint range (elbow.range_deg)"
        )
    consistency = check_dynamic_consistency(
        moment_correlations,
        min_moment_correlation=spec.min_moment_correlation,
        not_applicable=consistency_not_applicable,
    )
    for cv in [consistency] + check_forward_dynamics(
        simulation,
        joint_range_deg=spec.joint_range_deg,
        pin_tolerance_deg=spec.pin_tolerance_deg,
        max_pinned_fraction=spec.max_pinned_fraction,
        error=simulation_error,
    ):
        rows.append(
            _row(
                spec,
                participant=participant_id,
                trial=ALL_TRIALS,
                muscle="",
                criterion=cv.criterion,
                value=cv.value,
                status=cv.status,
                note=cv.note,
            )
        )
    return pd.DataFrame(rows, columns=list(TABLE_COLUMNS))


def screen_participant(
    recordings: Sequence[Any],
    activations: pd.DataFrame,
    cycles: pd.DataFrame,
    *,
    spec: ScreeningSpec,
    filters: FilterSpec,
    muscles: Sequence[str],
    simulation: pd.DataFrame | None = None,
    simulation_error: str | None = None,
    moment_correlations: pd.DataFrame | None = None,
    consistency_not_applicable: str | None = None,
) -> pd.DataFrame:
    """Every criterion of one participant from its raw recordings: :func:`measure_participant`, then
    :func:`screen_metrics` (the workflow runs the two halves in different jobs).

    Args:
        recordings: the participant's raw :class:`emgsim.emg.readers.Recording` objects.
        activations: the participant's ``activations.parquet`` table.
        cycles: the participant's ``cycles.tsv`` table.
        spec: thresholds.
        filters: preprocessing filters.
        muscles: model muscles.
        simulation: the healthy baseline simulation table, if one exists.
        simulation_error: the integrator's error if the baseline simulation failed.
        moment_correlations, consistency_not_applicable: as :func:`screen_metrics`.

    Raises:
        EmgsimError: a recording's trial has no rows in the activations or cycles table.
    """
    metrics = measure_participant(
        recordings, activations, cycles, spec=spec, filters=filters, muscles=muscles
    )
    return screen_metrics(
        metrics,
        participant_id=recordings[0].participant_id,
        spec=spec,
        simulation=simulation,
        simulation_error=simulation_error,
        moment_correlations=moment_correlations,
        consistency_not_applicable=consistency_not_applicable,
    )


# ---------------------------------------------------------------------------------------------------------
# Participant summary and the choice of the representative dataset
# ---------------------------------------------------------------------------------------------------------
#: Criteria that gate a dataset but do not rank its typicality (:func:`participant_metrics` leaves them out).
#: The paper chose its representative "based on signal quality and movement consistency" (§3.1); the
#: dynamic-consistency r (our addition) says whether the EMG and the angle belong to one movement, not how
#: typical a recording is. Measured on the committed cohort: ranking by it too would move the representative
#: from P03 to P01 (distances 0.80 against 0.85) on values that are all noise around -0.1. The outlier
#: ratio is a defect detector (a spike), not a measure of typicality: on clean data it only restates the
#: burst-to-rest contrast the SNR already ranks.
UNRANKED_CRITERIA: tuple[str, ...] = ("moment_corr", "outlier_ratio")


def participant_metrics(table: pd.DataFrame) -> pd.DataFrame:
    """Per participant the median of every evaluated criterion's value over trials and muscles: the metrics
    that rank typicality (:func:`distances_to_median`).

    Returns:
        A table indexed by ``participant_id`` (sorted) with one column per criterion (in :data:`CRITERIA`
        order); criteria never evaluated for anyone and the :data:`UNRANKED_CRITERIA` are left out, a
        participant without a value has NaN.
    """
    evaluated = table[
        table["status"].isin(["pass", "fail"])
        & np.isfinite(table["value"])
        & ~table["criterion"].isin(UNRANKED_CRITERIA)
    ]
    wide = evaluated.groupby(["participant_id", "criterion"])["value"].median().unstack("criterion")
    columns = [c for c in CRITERIA if c in wide.columns]
    return wide.reindex(columns=columns).sort_index()


def distances_to_median(metrics: pd.DataFrame) -> tuple[pd.Series, list[str], list[str]]:
    """Root-mean-square robust z-score of each participant's metrics from the cohort median.

    Each metric is centred on the cohort median and scaled by 1.4826 x the median absolute deviation (MAD);
    metrics with zero MAD (no spread, e.g. no saturation anywhere) or missing for someone cannot rank the
    participants and are left out.

    Returns:
        ``(distance per participant, metrics used, metrics left out)``; with no usable metric every distance
        is 0.
    """
    used, dropped = [], []
    z_parts = []
    for c in metrics.columns:
        x = metrics[c]
        mad = float(np.median(np.abs(x - x.median()))) if x.notna().all() else math.nan
        if not (math.isfinite(mad) and mad > 0):
            dropped.append(c)
            continue
        used.append(c)
        z_parts.append((x - x.median()) / (1.4826 * mad))
    if not z_parts:
        return pd.Series(0.0, index=metrics.index, name="distance_to_cohort_median"), used, dropped
    z = pd.concat(z_parts, axis=1)
    dist = np.sqrt((z**2).mean(axis=1))
    return dist.rename("distance_to_cohort_median"), used, dropped


def participant_summary(table: pd.DataFrame) -> pd.DataFrame:
    """Participant-level summary of ``screening.tsv``: failures, criteria not evaluated, pass/fail.

    Columns: ``participant_id, n_trials, n_evaluated, n_failed, failed_criteria, not_evaluated, passed``;
    ``failed_criteria`` lists ``criterion (n rows)`` entries, ``passed`` is true when nothing failed.
    """
    rows = []
    for pid, part in table.groupby("participant_id", sort=True):
        failed = part[part["status"] == "fail"]
        counts = failed.groupby("criterion", sort=False).size()
        order = [c for c in CRITERIA if c in counts.index]
        rows.append(
            {
                "participant_id": pid,
                "n_trials": int(part.loc[part["trial"] != ALL_TRIALS, "trial"].nunique()),
                "n_evaluated": int(part["status"].isin(["pass", "fail"]).sum()),
                "n_failed": int(len(failed)),
                "failed_criteria": ";".join(f"{c} ({int(counts[c])})" for c in order),
                "not_evaluated": ";".join(
                    dict.fromkeys(part.loc[part["status"] == "not_evaluated", "criterion"])
                ),
                "passed": bool(failed.empty),
            }
        )
    return pd.DataFrame(rows)


#: Columns :func:`select_representative` needs in the summary besides :func:`participant_summary`'s: the
#: recorded angle's range over the participant's cycles (:func:`angle_range_deg`, NaN without an angle) and
#: the plausible cycles in its passing trials (:func:`passing_cycle_count`).
SELECTION_COLUMNS: tuple[str, ...] = ("angle_range_deg", "n_passing_cycles")
#: Two distances to the cohort median within this relative tolerance are a tie (equal up to rounding).
TIE_RTOL = 1e-9
#: The tie rule of :func:`select_representative`, as selection.md states it.
TIE_RULE = (
    "a participant whose recorded angle moves first, then the one with more passing cycles (plausible cycles "
    "in trials that pass every per-trial criterion), then the lower participant id"
)


@dataclass(frozen=True)
class Selection:
    """The representative dataset and why it was chosen."""

    participant_id: str
    reason: Literal["median_closest", "override", "flagged_median_closest"]
    flagged: bool  # the chosen dataset fails at least one criterion
    failing_criteria: str  # of the chosen dataset, as in the summary
    distance_to_cohort_median: float
    # other candidates at the same distance, lost the tie by TIE_RULE (sorted)
    tied_with: tuple[str, ...] = ()
    # candidates left out of the automatic choice: no recorded angle, or one that does not move, while another
    # candidate's angle moves (they cannot represent kinematic claims; sorted)
    excluded_no_motion: tuple[str, ...] = ()


def select_representative(
    summary: pd.DataFrame,
    distances: pd.Series,
    *,
    override: str | None,
    allow_flagged: bool,
    min_angle_range_deg: float,
) -> Selection:
    """Choose the representative: the passing participant closest to the cohort median (paper §3.1).

    Args:
        summary: :func:`participant_summary` output with the :data:`SELECTION_COLUMNS`.
        distances: :func:`distances_to_median` distances, indexed by participant.
        override: a participant id that wins over the automatic choice (``screening.representative``).
        allow_flagged: if no participant passes, continue with the closest one (flagged) instead of stopping.
        min_angle_range_deg: a recorded angle whose range over the cycles is below this does not move
            (``segmentation.min_excursion_deg``, the smallest flexion that counts as a cycle) (deg).

    The candidates are the passing participants (with ``allow_flagged`` and none passing: all). If any
    candidate's recorded angle moves, the candidates without an angle or with an angle that does not move are
    left out (``excluded_no_motion``): the representative stands for the paper's kinematic claims. Among the
    rest the smallest distance wins; distances equal within :data:`TIE_RTOL` are a tie, broken by
    :data:`TIE_RULE` (``tied_with`` names the others), so the choice is deterministic. The override wins over
    all of this.

    Raises:
        ConfigError: the override is not a screened participant.
        EmgsimError: the summary lacks a :data:`SELECTION_COLUMNS` column.
        ScreeningError: no participant passes and ``allow_flagged`` is false; the message lists every
            participant's failing criteria.
    """
    missing = [c for c in SELECTION_COLUMNS if c not in summary.columns]
    if missing:
        raise EmgsimError(f"select_representative: the summary lacks column(s) {', '.join(missing)}")
    info = summary.set_index("participant_id")
    if override is not None:
        if override not in info.index:
            raise ConfigError(
                f"screening.representative: {override!r} is not a screened participant "
                f"(expected one of {', '.join(info.index)})"
            )
        row = info.loc[override]
        return Selection(
            override,
            "override",
            not bool(row["passed"]),
            str(row["failed_criteria"]),
            float(distances[override]),
        )
    passing = [p for p in info.index if bool(info.loc[p, "passed"])]
    if passing:
        candidates, reason, flagged = passing, "median_closest", False
    elif allow_flagged:
        candidates, reason, flagged = list(info.index), "flagged_median_closest", True
    else:
        lines = [f"  {p}: {info.loc[p, 'failed_criteria']}" for p in info.index]
        raise ScreeningError(
            "no dataset passes every screening criterion (criterion (failing rows)):\n"
            + "\n".join(lines)
            + "\nfix the data, revise the thresholds in config/config.yaml (screening:), or set "
            "screening.allow_flagged: true to continue with flagged data"
        )
    angle_range = info["angle_range_deg"].astype(float)
    moving = {
        p: bool(np.isfinite(angle_range[p]) and angle_range[p] >= min_angle_range_deg) for p in info.index
    }
    excluded: tuple[str, ...] = ()
    if any(moving[p] for p in candidates):
        excluded = tuple(sorted(p for p in candidates if not moving[p]))
        candidates = [p for p in candidates if moving[p]]
    nearest = min(float(distances[p]) for p in candidates)
    tied = [
        p for p in candidates if math.isclose(float(distances[p]), nearest, rel_tol=TIE_RTOL, abs_tol=1e-12)
    ]
    best = min(tied, key=lambda p: (not moving[p], -int(info.loc[p, "n_passing_cycles"]), p))
    return Selection(
        best,
        reason,
        flagged,
        str(info.loc[best, "failed_criteria"]),
        float(distances[best]),
        tied_with=tuple(sorted(p for p in tied if p != best)),
        excluded_no_motion=excluded,
    )


def typical_cycle(
    activations: pd.DataFrame,
    *,
    muscles: Sequence[str],
    n_points: int,
    eligible_trials: Sequence[str] | None = None,
    excluded_cycles: Collection[tuple[str, int]] = (),
) -> dict[str, Any]:
    """The participant's typical cycle: the one closest to the participant's median cycle.

    Every cycle is time-normalised (0-100 %, ``n_points``); the median cycle is the pointwise median over the
    cycles of all trials, the ``excluded_cycles`` left out. A cycle's distance is the RMS over channels and
    points of its deviation from the median divided by the median's peak-to-peak range (dimensionless), over
    the elbow angle (if recorded) and the envelopes of the recorded muscles (channels whose median is flat,
    i.e. absent muscles, are left out).

    Args:
        activations: the participant's ``activations.parquet`` table.
        muscles: model muscles.
        n_points: points of the normalised cycle.
        eligible_trials: trials the typical cycle may come from (e.g. those passing every criterion);
            ``None`` = all. The median is always over all (not excluded) cycles.
        excluded_cycles: ``(trial, cycle)`` keys that are neither part of the median nor eligible: the cycles
            flagged implausible in ``cycles.tsv`` (:func:`emgsim.emg.preprocess.flag_implausible_cycles`).

    Returns:
        A ``selected_cycles.tsv`` row: ``participant_id`` is left for the caller, ``initial_angle_deg`` is the
        recorded angle at the cycle's onset (the first resampled sample equals the raw sample at the onset),
        NaN when no angle was recorded.

    Raises:
        EmgsimError: no eligible cycle (every cycle excluded, or none in the eligible trials).
    """
    keys = activations[["trial", "cycle"]].drop_duplicates().sort_values(["trial", "cycle"])
    excluded = {(str(t), int(c)) for t, c in excluded_cycles}
    all_keys = [(str(t), int(c)) for t, c in keys.itertuples(index=False)]
    keys = [k for k in all_keys if k not in excluded]
    if not keys:
        raise EmgsimError(
            f"no plausible cycle: all {len(all_keys)} cycles are flagged implausible (cycles.tsv), so none "
            "can be the typical (simulated) cycle; check the segmentation (config segmentation:, "
            "cycle_duration_s, max_cycle_deviation) or leave the participant out of the sheet"
        )
    channels = (["angle_deg"] if "angle_deg" in activations.columns else []) + list(muscles)
    grid = np.linspace(0.0, 100.0, n_points)
    groups = {k: g for k, g in activations.groupby(["trial", "cycle"], sort=True)}
    stacks = {
        ch: np.vstack([np.interp(grid, groups[k]["phase_pct"], groups[k][ch]) for k in keys])
        for ch in channels
    }
    sq = np.zeros(len(keys))
    n_used = 0
    for ch in channels:
        median = np.median(stacks[ch], axis=0)
        scale = float(np.ptp(median))
        if scale <= 0:
            continue
        sq += np.mean(((stacks[ch] - median) / scale) ** 2, axis=1)
        n_used += 1
    dist = np.sqrt(sq / max(n_used, 1))
    allowed = [i for i, k in enumerate(keys) if eligible_trials is None or k[0] in set(eligible_trials)]
    if not allowed:
        raise EmgsimError(f"no plausible cycle in the eligible trials {list(eligible_trials or [])}")
    best = min(allowed, key=lambda i: (dist[i], keys[i]))
    trial, cycle = keys[best]
    first = groups[(trial, cycle)].sort_values("time_s").iloc[0]
    angle0 = float(first["angle_deg"]) if "angle_deg" in activations.columns else math.nan
    return {
        "trial": trial,
        "cycle": cycle,
        "initial_angle_deg": angle0,
        "distance_to_median": float(dist[best]),
    }


def passing_trials(table: pd.DataFrame, participant: str) -> list[str]:
    """Trials of ``participant`` with no failing per-trial criterion (sorted)."""
    part = table[(table["participant_id"] == participant) & (table["trial"] != ALL_TRIALS)]
    failed = set(part.loc[part["status"] == "fail", "trial"])
    return sorted(set(part["trial"]) - failed)


def passing_cycle_count(
    activations: pd.DataFrame, *, trials: Collection[str], excluded_cycles: Collection[tuple[str, int]] = ()
) -> int:
    """Number of cycles of ``activations`` in ``trials`` that are not excluded (implausible): the passing
    cycles that break a tie between representatives (:func:`select_representative`)."""
    keys = {
        (str(t), int(c)) for t, c in activations[["trial", "cycle"]].drop_duplicates().itertuples(index=False)
    }
    excluded = {(str(t), int(c)) for t, c in excluded_cycles}
    return sum(1 for k in keys - excluded if k[0] in set(trials))


def angle_range_deg(activations: pd.DataFrame) -> float:
    """Range (max - min) of the recorded elbow angle over a participant's cycles (deg); ``nan`` without one.

    A range below ``segmentation.min_excursion_deg`` is an angle that does not move (a goniometer not attached
    or not read): it cannot represent kinematic claims (:func:`select_representative`).
    """
    if "angle_deg" not in activations.columns:
        return math.nan
    q = activations["angle_deg"].to_numpy(dtype=float)
    q = q[np.isfinite(q)]
    return float(np.ptp(q)) if q.size else math.nan


# ---------------------------------------------------------------------------------------------------------
# Text outputs: representative.txt and selection.md
# ---------------------------------------------------------------------------------------------------------
REPRESENTATIVE_KEYS: tuple[str, ...] = (
    "trial",
    "cycle",
    "initial_angle_deg",
    "reason",
    "flagged",
    "failing_criteria",
    "not_evaluated",
    "distance_to_cohort_median",
)


def representative_text(
    selection: Selection,
    cycle_row: Mapping[str, Any],
    *,
    not_evaluated: str,
    provenance: Mapping[str, Any] | None = None,
) -> str:
    """``representative.txt``: the participant id on the first line, then ``key: value`` lines.

    Keys: :data:`REPRESENTATIVE_KEYS`, then the ``provenance`` items (e.g. config hash, code version).
    ``flagged: true`` means the dataset fails a criterion (only with an override or
    ``screening.allow_flagged``); downstream outputs carry it in their metadata.
    """
    values = {
        "trial": cycle_row["trial"],
        "cycle": int(cycle_row["cycle"]),
        "initial_angle_deg": f"{float(cycle_row['initial_angle_deg']):.10g}",
        "reason": selection.reason,
        "flagged": str(selection.flagged).lower(),
        "failing_criteria": selection.failing_criteria,
        "not_evaluated": not_evaluated,
        "distance_to_cohort_median": f"{selection.distance_to_cohort_median:.6g}",
    }
    extra = "".join(f"{k}: {v}\n" for k, v in sorted((provenance or {}).items()))
    body = "".join(f"{k}: {values[k]}\n" for k in REPRESENTATIVE_KEYS)
    return selection.participant_id + "\n" + body + extra


def read_representative(path: Path | str) -> dict[str, Any]:
    """Parse ``representative.txt`` (see :func:`representative_text`).

    Returns:
        ``participant_id`` plus the :data:`REPRESENTATIVE_KEYS` (``cycle`` int, ``initial_angle_deg`` float,
        ``flagged`` bool, the others str).

    Raises:
        EmgsimError: the file does not follow the format (names the file and the missing key).
    """
    path = Path(path)
    lines = path.read_text().splitlines()
    if not lines or not lines[0].strip():
        raise EmgsimError(f"{path}: expected the participant id on the first line")
    out: dict[str, Any] = {"participant_id": lines[0].strip()}
    for line in lines[1:]:
        key, sep, value = line.partition(": ")
        if not sep and line.endswith(":"):
            key, value = line[:-1], ""
        out[key] = value
    missing = [k for k in REPRESENTATIVE_KEYS if k not in out]
    if missing:
        raise EmgsimError(f"{path}: missing key(s) {', '.join(missing)}")
    out["cycle"] = int(out["cycle"])
    out["initial_angle_deg"] = float(out["initial_angle_deg"])
    out["flagged"] = out["flagged"] == "true"
    out["distance_to_cohort_median"] = float(out["distance_to_cohort_median"])
    return out
