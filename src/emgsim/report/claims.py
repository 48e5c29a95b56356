"""The paper's claims against our results (``results/paper/comparison.md``).

Owns the decision rules (:data:`RULES`, name -> function of our results and a claim's arguments), the loader
of the claims themselves, which are data (``emgsim/data/reference/claims.yaml``, checked by
:func:`load_claims` against ``emgsim/schemas/claims.schema.yaml``, :data:`RULES` and Table 4), their
tolerances (:class:`ClaimTolerances`, config section ``claims``), :func:`compare_claims` and
:func:`comparison_markdown`. Published numbers are read through :mod:`emgsim.reference`, never typed here; it
imports only that, ``emgsim`` (muscle groups), ``emgsim.study.mqi`` (component names) and
``emgsim.report.render``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import jsonschema
import numpy as np
import pandas as pd

from emgsim import EXTENSORS, FLEXORS
from emgsim.config import config_block
from emgsim.reference import (
    FAMILY_CONDITIONS,
    TABLE3_COLUMNS,
    TABLE4_COLUMNS,
    ReferenceDataError,
    load_table3,
    load_table4,
)
from emgsim.report.render import render_table
from emgsim.resources import reference_path, schema_path
from emgsim.study.mqi import COMPONENTS
from emgsim.yamlio import load_bundled, read_yaml

# ----------------------------------------------------------------------------------------------------------
# tolerances of the decision rules, and our results addressed by the paper's condition ids


@dataclass(frozen=True)
class ClaimTolerances:
    """Decision rules of :func:`compare_claims` (config section ``claims``).

    Attributes:
        ratio_abs: a quantitative claim about values relative to healthy is "yes" when each of our ratios is
            within this absolute distance of the paper's ratio (dimensionless).
        mqi_points: a quantitative MQI claim is "yes" when each of our MQIs is within this many points.
        phase_pct: phases within this many percent of the cycle count as "similar".
        preserved_correlation: an angle waveform with correlation to healthy at least this is "preserved".
        return_fraction_of_rom: a return error larger than this fraction of the healthy ROM means the
            starting position is "not reached".
        similar_mqi_points: two MQIs within this many points are "similar".
        input_ratio_abs: tolerance on ratios of the prescribed excitations (scenario inputs), which should
            follow the scenario definition exactly.
        end_deviation_fraction: the angle deviation at movement initiation/termination counts as "minimal"
            when below this fraction of the largest deviation.
    """

    ratio_abs: float
    mqi_points: float
    phase_pct: float
    preserved_correlation: float
    return_fraction_of_rom: float
    similar_mqi_points: float
    input_ratio_abs: float
    end_deviation_fraction: float

    @classmethod
    def from_mapping(cls, config: Mapping[str, float], *, where: str = "config claims") -> ClaimTolerances:
        """Build from a config mapping (the ``claims`` section); keys left out take the schema's defaults
        (:func:`emgsim.config.config_block`); unknown keys raise ``ValueError``."""
        known = {f.name for f in fields(cls)}
        unknown = sorted(set(config) - known)
        if unknown:
            raise ValueError(f"{where}: unknown key(s) {unknown}; expected some of {sorted(known)}")
        values = {k: float(v) for k, v in {**config_block({}, "claims"), **config}.items()}
        bad = [k for k, v in values.items() if not (v >= 0 and math.isfinite(v))]
        if bad:
            raise ValueError(f"{where}: {bad} must be finite and >= 0")
        return cls(**values)


class _MissingData(LookupError):
    """A value a claim needs is not in our results."""


@dataclass
class _Results:
    """Our results of one participant, addressed by the paper's condition ids."""

    outcomes: pd.DataFrame  # wide, index scenario
    scores: pd.DataFrame  # index (family, scenario), columns scores + mqi
    scenario_map: Mapping[str, str]
    family_map: Mapping[str, str]
    tol: ClaimTolerances

    def value(self, condition: str, measure: str) -> float:
        scenario = self.scenario_map.get(condition, condition)
        if scenario not in self.outcomes.index or measure not in self.outcomes.columns:
            raise _MissingData(f"{measure} of {scenario}")
        value = float(self.outcomes.loc[scenario, measure])
        if not np.isfinite(value):
            raise _MissingData(f"{measure} of {scenario} is not finite")
        return value

    def values(self, conditions: Sequence[str], measure: str) -> np.ndarray:
        return np.array([self.value(c, measure) for c in conditions])

    def score(self, family: str, condition: str, column: str) -> float:
        key = (self.family_map.get(family, family), self.scenario_map.get(condition, condition))
        if key not in self.scores.index or column not in self.scores.columns:
            raise _MissingData(f"{column} of {key}")
        value = float(self.scores.loc[key, column])
        if not np.isfinite(value):
            raise _MissingData(f"{column} of {key} is not finite")
        return value

    def scores_of(self, family: str, conditions: Sequence[str], column: str) -> np.ndarray:
        return np.array([self.score(family, c, column) for c in conditions])


Evaluation = tuple[str, str]  # (our value as text, "yes" | "partial" | "no")


# ----------------------------------------------------------------------------------------------------------
# decision rules: functions of our results and the claim's arguments -> (our value as text, verdict)


def _fmt(values: Sequence[float], digits: int = 2) -> str:
    return ", ".join(f"{v:.{digits}f}" for v in values)


def _with_unit(text: str, unit: str) -> str:
    return f"{text} {unit}" if unit else text


def _monotone(values: np.ndarray, *, decreasing: bool) -> bool:
    d = np.diff(values)
    return bool(np.all(d < 0) if decreasing else np.all(d > 0))


def _family_drop(r: _Results, family: str) -> float:
    conds = ("healthy", *FAMILY_CONDITIONS[family])
    values = r.scores_of(family, conds, "mqi")
    return float(values[0] - values[-1])


def _driven(r: _Results, muscles: Sequence[str]) -> list[str]:
    """Muscles with a non-zero healthy excitation (absent muscles are not driven, §2.1)."""
    driven = [m for m in muscles if r.value("healthy", f"{m}_peak_excitation") > 0]
    if not driven:
        raise _MissingData(f"a driven muscle among {list(muscles)}")
    return driven


def _excitation_ratios(
    r: _Results, muscles: Sequence[str], conditions: Sequence[str], kind: str
) -> np.ndarray:
    """(muscle, condition) ratios of peak or mean excitation to healthy."""
    return np.array(
        [
            [
                r.value(c, f"{m}_{kind}_excitation") / r.value("healthy", f"{m}_{kind}_excitation")
                for c in conditions
            ]
            for m in muscles
        ]
    )


def _tol(r: _Results, key: str) -> float:
    return float(getattr(r.tol, key))


def trend(
    r: _Results, *, measure: str, conditions: Sequence[str], direction: str, digits: int = 2, unit: str = ""
) -> Evaluation:
    """Strictly monotone over healthy + conditions (partial: the last condition beyond healthy)."""
    values = r.values(["healthy", *conditions], measure)
    decreasing = direction == "decreasing"
    text = _with_unit(_fmt(values, digits), unit)
    if _monotone(values, decreasing=decreasing):
        return text, "yes"
    overall = values[-1] < values[0] if decreasing else values[-1] > values[0]
    return text, "partial" if overall else "no"


def ratio_to_healthy(
    r: _Results, *, measure: str, conditions: Sequence[str], paper: Mapping[str, float], tolerance: str
) -> Evaluation:
    """Our ratios to healthy each within ``tolerance`` of the paper's (partial: same side of 1)."""
    base = r.value("healthy", measure)
    ours = r.values(conditions, measure) / base
    ratios = np.asarray([paper[c] / paper["healthy"] for c in conditions])
    text = f"ratios to healthy {_fmt(ours)} (healthy {base:.2f})"
    if np.all(np.abs(ours - ratios) <= _tol(r, tolerance)):
        return text, "yes"
    same_direction = np.all(np.sign(ours - 1.0) == np.sign(ratios - 1.0))
    return text, "partial" if same_direction else "no"


def mqi_values(r: _Results, *, family: str, paper: Mapping[str, float], tolerance: str) -> Evaluation:
    """MQI of healthy + the family's conditions within ``tolerance`` points and strictly decreasing."""
    conditions = ("healthy", *FAMILY_CONDITIONS[family])
    ours = r.scores_of(family, conditions, "mqi")
    within = np.all(np.abs(ours - np.asarray([paper[c] for c in conditions])) <= _tol(r, tolerance))
    ordered = _monotone(ours, decreasing=True)
    verdict = "yes" if within and ordered else ("partial" if ordered else "no")
    return _fmt(ours, 1), verdict


def input_scaling(
    r: _Results,
    *,
    muscles: Sequence[str],
    conditions: Sequence[str],
    targets: Sequence[float],
    phase_pct: float,
    tolerance: str,
) -> Evaluation:
    """Driven muscles' peak excitation ratios at ``targets`` and their peak phase within ``phase_pct``."""
    driven = _driven(r, muscles)
    ratios = _excitation_ratios(r, driven, conditions, "peak")
    phase = np.array(
        [[r.value(c, f"{m}_peak_excitation_phase_pct") for c in ("healthy", *conditions)] for m in driven]
    )
    scaled = bool(np.all(np.abs(ratios - np.asarray(targets)) <= _tol(r, tolerance)))
    timed = bool(np.all(np.abs(phase - phase[:, :1]) <= phase_pct))
    text = "; ".join(f"{m} peak ratios {_fmt(row)}" for m, row in zip(driven, ratios, strict=True))
    return text, "yes" if scaled and timed else ("partial" if scaled or timed else "no")


def inputs_unchanged(
    r: _Results, *, muscles: Sequence[str], conditions: Sequence[str], kinds: Sequence[str], tolerance: str
) -> Evaluation:
    """Driven muscles' excitation ratios (each of ``kinds``: peak, mean) within ``tolerance`` of 1."""
    driven = _driven(r, muscles)
    ratios = np.concatenate([_excitation_ratios(r, driven, conditions, k).ravel() for k in kinds])
    ok = bool(np.all(np.abs(ratios - 1.0) <= _tol(r, tolerance)))
    return f"{', '.join(driven)} {'/'.join(kinds)} ratios {_fmt(ratios)}", "yes" if ok else "no"


def mean_activation_similar(
    r: _Results, *, muscles: Sequence[str], conditions: Sequence[str], tolerance: str
) -> Evaluation:
    """Driven muscles' mean excitation ratios within ``tolerance`` of 1."""
    driven = _driven(r, muscles)
    ratios = _excitation_ratios(r, driven, conditions, "mean")
    ok = bool(np.all(np.abs(ratios - 1.0) <= _tol(r, tolerance)))
    return f"mean excitation ratios {_fmt(ratios.ravel())}", "yes" if ok else "no"


def coactivation_inputs(
    r: _Results, *, conditions: Sequence[str], antagonist_targets: Sequence[float], tolerance: str
) -> Evaluation:
    """Flexor peak ratios 1 and extensor peak ratios at ``antagonist_targets`` (partial: flexors only)."""
    flexors, ext = _driven(r, FLEXORS), _driven(r, EXTENSORS)
    f_ratios = _excitation_ratios(r, flexors, conditions, "peak")
    e_ratios = _excitation_ratios(r, ext, conditions, "peak")
    tol = _tol(r, tolerance)
    f_ok = bool(np.all(np.abs(f_ratios - 1.0) <= tol))
    e_ok = bool(np.all(np.abs(e_ratios - np.asarray(antagonist_targets)) <= tol))
    text = f"flexor peak ratios {_fmt(f_ratios.ravel())}; extensor {_fmt(e_ratios.ravel())}"
    return text, "yes" if f_ok and e_ok else ("partial" if f_ok else "no")


def phase_shift_earlier(
    r: _Results,
    *,
    measure: str,
    conditions: Sequence[str],
    paper_range_pct: Sequence[float],
    slack_pct: float,
) -> Evaluation:
    """Each condition's phase earlier than healthy by the paper's range widened by ``slack_pct``."""
    h = r.value("healthy", measure)
    d = [h - r.value(c, measure) for c in conditions]
    lo, hi = paper_range_pct
    ok = all(lo - slack_pct <= x <= hi + slack_pct for x in d)
    return f"{_fmt(d, 1)} % of cycle earlier", "yes" if ok else ("partial" if all(x > 0 for x in d) else "no")


def not_returned_at_last(r: _Results, *, conditions: Sequence[str], tolerance: str) -> Evaluation:
    """Only the last condition's return error exceeds ``tolerance`` x healthy ROM (partial: last does)."""
    limit = _tol(r, tolerance) * r.value("healthy", "rom_deg")
    errs = r.values(("healthy", *conditions), "return_error_deg")
    not_returned = np.abs(errs) > limit
    text = f"return error {_fmt(errs, 1)} deg (limit {limit:.1f})"
    if not_returned[-1] and not not_returned[:-1].any():
        return text, "yes"
    return text, "partial" if not_returned[-1] else "no"


def reduction_vs_healthy(
    r: _Results,
    *,
    measure: str,
    condition: str,
    paper_reduction: float,
    proportional_reduction: float,
    tolerance: str,
) -> Evaluation:
    """Relative reduction from healthy within ``tolerance`` of the paper's (partial: > proportional)."""
    ratio = r.value(condition, measure) / r.value("healthy", measure)
    reduction = 1.0 - ratio
    tol = _tol(r, tolerance)
    verdict = (
        "yes"
        if abs(reduction - paper_reduction) <= tol
        else ("partial" if reduction > proportional_reduction else "no")
    )
    return f"{100 * reduction:.1f} % reduction", verdict


def lowered_then_raised(
    r: _Results,
    *,
    measure: str,
    lowered: Sequence[str],
    raised: Sequence[str],
    digits: int = 2,
    unit: str = "",
) -> Evaluation:
    """``lowered`` below healthy, healthy < ``raised`` strictly increasing (partial: all raised above)."""
    v = r.values(("healthy", *lowered, *raised), measure)
    h, low, high = v[0], v[1 : 1 + len(lowered)], v[1 + len(lowered) :]
    ok = bool(np.all(low < h)) and _monotone(np.concatenate([[h], high]), decreasing=False)
    higher = bool(np.all(high > h))
    return _with_unit(_fmt(v, digits), unit), "yes" if ok else ("partial" if higher else "no")


def deviation_mid_flexion(
    r: _Results, *, conditions: Sequence[str], start_pct: float, tolerance: str
) -> Evaluation:
    """Largest angle deviation between ``start_pct`` and the healthy peak-flexion phase, small at the ends."""
    peak_phase = r.value("healthy", "peak_flexion_phase_pct")
    where = r.values(conditions, "angle_max_deviation_phase_pct")
    size = r.values(conditions, "angle_max_deviation_deg")
    ends = r.values(conditions, "angle_end_deviation_deg")
    mid = bool(np.all((where >= start_pct) & (where <= peak_phase)))
    small_ends = bool(np.all(ends < _tol(r, tolerance) * size))
    text = (
        f"largest deviation at {_fmt(where, 0)} % (flexion phase ends {peak_phase:.0f} %); "
        f"ends {_fmt(ends, 1)} deg"
    )
    return text, "yes" if mid and small_ends else ("partial" if mid or small_ends else "no")


def timing_shift(r: _Results, *, measure: str, conditions: Sequence[str], min_shift_pct: float) -> Evaluation:
    """The last condition's phase differs from healthy by more than ``min_shift_pct``."""
    v = r.values(("healthy", *conditions), measure)
    return f"{_fmt(v, 1)} % of cycle", "yes" if abs(v[-1] - v[0]) > min_shift_pct else "no"


def lower_than_healthy(
    r: _Results, *, measure: str, condition: str, digits: int = 2, unit: str = ""
) -> Evaluation:
    """The condition's value below healthy."""
    h, s = r.value("healthy", measure), r.value(condition, measure)
    return _with_unit(f"{h:.{digits}f} -> {s:.{digits}f}", unit), "yes" if s < h else "no"


def similar_then_constrained(
    r: _Results,
    *,
    measure: str,
    label: str,
    similar: Sequence[str],
    constrained: Sequence[str],
    tolerance: str,
) -> Evaluation:
    """Ratios to healthy of ``similar`` within ``tolerance`` of 1, of ``constrained`` below 1 - tolerance."""
    conditions = (*similar, *constrained)
    ratios = r.values(conditions, measure) / r.value("healthy", measure)
    tol = _tol(r, tolerance)
    similar_ok = bool(np.all(np.abs(ratios[: len(similar)] - 1.0) <= tol))
    limited = bool(np.all(ratios[len(similar) :] < 1.0 - tol))
    verdict = "yes" if similar_ok and limited else ("partial" if limited else "no")
    return f"{label} ratios {'/'.join(conditions)} {_fmt(ratios)}", verdict


def below_mid_range(r: _Results, *, measure: str, condition: str) -> Evaluation:
    """The condition's angle below half the healthy one (mid-range of the healthy excursion), in deg."""
    healthy_peak = r.value("healthy", measure)
    value = r.value(condition, measure)
    return (
        f"{value:.1f} deg vs mid-range {healthy_peak / 2:.1f} deg",
        "yes" if value < healthy_peak / 2 else "no",
    )


def similar_to_healthy(
    r: _Results, *, measure: str, conditions: Sequence[str], unit: str, tolerance: str
) -> Evaluation:
    """Every condition within ``tolerance`` of healthy."""
    v = r.values(("healthy", *conditions), measure)
    ok = float(np.max(np.abs(v - v[0]))) <= _tol(r, tolerance)
    return _with_unit(_fmt(v, 1), unit), "yes" if ok else "no"


def largest_at_last(r: _Results, *, measure: str, conditions: Sequence[str], unit: str) -> Evaluation:
    """Strictly increasing over healthy + conditions (partial: the last condition largest)."""
    v = r.values(("healthy", *conditions), measure)
    largest = int(np.argmax(v)) == len(v) - 1
    verdict = "yes" if largest and _monotone(v, decreasing=False) else ("partial" if largest else "no")
    return _with_unit(_fmt(v, 1), unit), verdict


def tremor_oscillation_increasing(r: _Results, *, conditions: Sequence[str]) -> Evaluation:
    """Tremor moment amplitude and oscillation index strictly increasing (partial: amplitude up)."""
    v = r.values(conditions, "tremor_moment_amplitude_nm")
    oi = r.values(("healthy", *conditions), "oscillation_index")
    ok = _monotone(v, decreasing=False) and _monotone(oi, decreasing=False)
    return f"tremor moment amplitude {_fmt(v)} N m; OI {_fmt(oi, 3)}", "yes" if ok else (
        "partial" if v[-1] > v[0] else "no"
    )


def kinematics_preserved_oscillation_up(
    r: _Results, *, conditions: Sequence[str], tolerance: str
) -> Evaluation:
    """Angle correlation to healthy >= ``tolerance`` and the last condition's OI above healthy."""
    corr = r.values(conditions, "angle_correlation")
    oi = r.values(("healthy", *conditions), "oscillation_index")
    kin_ok = bool(np.all(corr >= _tol(r, tolerance)))
    osc_ok = bool(oi[-1] > oi[0])
    text = f"angle r {_fmt(corr, 3)}; OI {oi[0]:.3f} -> {oi[-1]:.3f}"
    return text, "yes" if kin_ok and osc_ok else ("partial" if kin_ok or osc_ok else "no")


def periodic_kinematics(r: _Results, *, conditions: Sequence[str], frequency_hz: float) -> Evaluation:
    """Angle oscillation at the moment's tremor frequency (within ``frequency_hz``), amplitude increasing."""
    fa = r.values(conditions, "tremor_angle_frequency_hz")
    fm = r.values(conditions, "tremor_moment_frequency_hz")
    amp = r.values(conditions, "tremor_angle_amplitude_deg")
    periodic = bool(np.all(np.abs(fa - fm) <= frequency_hz))
    growing = _monotone(amp, decreasing=False)
    text = f"angle oscillation {_fmt(amp, 3)} deg at {_fmt(fa)} Hz (moment {_fmt(fm)} Hz)"
    return text, "yes" if periodic and growing else ("partial" if periodic else "no")


def moment_ratio_below_rom_ratio(r: _Results, *, condition: str) -> Evaluation:
    """Peak-moment ratio to healthy below the ROM ratio to healthy."""
    m = r.value(condition, "peak_moment_nm") / r.value("healthy", "peak_moment_nm")
    rom = r.value(condition, "rom_deg") / r.value("healthy", "rom_deg")
    return f"moment ratio {m:.2f}, ROM ratio {rom:.2f}", "yes" if m < rom else "no"


def moment_and_rom_lower(r: _Results, *, condition: str) -> Evaluation:
    """Peak moment and ROM both below healthy (partial: one of them)."""
    m = r.values(("healthy", condition), "peak_moment_nm")
    rom = r.values(("healthy", condition), "rom_deg")
    ok_m, ok_r = m[1] < m[0], rom[1] < rom[0]
    return f"peak moment {_fmt(m, 1)} N m; ROM {_fmt(rom, 1)} deg", "yes" if ok_m and ok_r else (
        "partial" if ok_m or ok_r else "no"
    )


def moment_up_kinematics_preserved(
    r: _Results, *, condition: str, conditions: Sequence[str], tolerance: str
) -> Evaluation:
    """Peak moment of ``condition`` above healthy and angle correlation of ``conditions`` >= ``tolerance``."""
    moments = r.values(("healthy", condition), "peak_moment_nm")
    corr = r.values(conditions, "angle_correlation")
    up = moments[1] > moments[0]
    kin = bool(np.all(corr >= _tol(r, tolerance)))
    text = f"peak moment {moments[0]:.1f} -> {moments[1]:.1f} N m; angle r {_fmt(corr, 3)}"
    return text, "yes" if up and kin else ("partial" if up or kin else "no")


def smaller_mqi_drop(r: _Results, *, family: str, than: str, labels: Sequence[str]) -> Evaluation:
    """MQI drop (healthy - last condition) of ``family`` smaller than that of ``than``."""
    c, w = _family_drop(r, family), _family_drop(r, than)
    return f"MQI drop {labels[0]} {c:.1f} vs {labels[1]} {w:.1f}", "yes" if c < w else "no"


def mqi_drop_among_largest(r: _Results, *, family: str, top: int) -> Evaluation:
    """The family's MQI drop among the ``top`` largest of all families."""
    drops = {f: _family_drop(r, f) for f in FAMILY_CONDITIONS}
    order = sorted(drops, key=drops.get, reverse=True)
    text = "MQI drops " + ", ".join(f"{f} {drops[f]:.1f}" for f in order)
    return text, "yes" if order.index(family) < top else "no"


def similar_mqi(
    r: _Results,
    *,
    family: str,
    condition: str,
    other_family: str,
    other_condition: str,
    labels: Sequence[str],
    tolerance: str,
) -> Evaluation:
    """Two MQIs within ``tolerance`` points."""
    s, w = r.score(family, condition, "mqi"), r.score(other_family, other_condition, "mqi")
    return f"{labels[0]} {s:.1f} vs {labels[1]} {w:.1f}", (
        "yes" if abs(s - w) <= _tol(r, tolerance) else "no"
    )


def smallest_mqi_drop(r: _Results, *, family: str) -> Evaluation:
    """The family has the smallest MQI drop of all families."""
    drops = {f: _family_drop(r, f) for f in FAMILY_CONDITIONS}
    smallest = min(drops, key=drops.get)
    return "MQI drops " + ", ".join(f"{f} {v:.1f}" for f, v in drops.items()), (
        "yes" if smallest == family else "no"
    )


def component_drives_drop(r: _Results, *, family: str, component: str) -> Evaluation:
    """``component`` has the largest score drop from healthy to the family's last condition."""
    cond = FAMILY_CONDITIONS[family][-1]
    drops = {
        c: r.score(family, "healthy", f"{c}_score") - r.score(family, cond, f"{c}_score") for c in COMPONENTS
    }
    biggest = max(drops, key=drops.get)
    return "score drops " + ", ".join(f"{c} {v:.3f}" for c, v in drops.items()), (
        "yes" if biggest == component else "no"
    )


def mqi_decreasing_in_every_family(r: _Results) -> Evaluation:
    """MQI strictly decreasing with severity in every family (partial: in some)."""
    ok = []
    for family, conds in FAMILY_CONDITIONS.items():
        ok.append(_monotone(r.scores_of(family, ("healthy", *conds), "mqi"), decreasing=True))
    n = sum(ok)
    return f"MQI strictly decreasing with severity in {n} of {len(ok)} families", (
        "yes" if n == len(ok) else ("partial" if n else "no")
    )


# ----------------------------------------------------------------------------------------------------------
# the registry of decision rules and the loader of emgsim/data/reference/claims.yaml

_REQUIRED = object()
_MUSCLE_GROUPS: dict[str, tuple[str, ...]] = {
    "flexors": FLEXORS,
    "extensors": EXTENSORS,
    "all": (*FLEXORS, *EXTENSORS),
}


@dataclass(frozen=True)
class Param:
    """One argument of a decision rule.

    Attributes:
        kind: how the YAML value is checked and converted (one of :data:`PARAM_KINDS`).
        default: the value when the claim omits the argument (``_REQUIRED``: it must be given).
        length: a list argument's length: a number, or the name of another list argument of the same rule.
    """

    kind: str
    default: Any = _REQUIRED
    length: int | str | None = None


@dataclass(frozen=True)
class Rule:
    """A decision rule: ``function(results, **args) -> (our value, verdict)`` and its parameters.

    ``paper_conditions`` gives, from the claim's arguments, the conditions the ``paper`` argument must cover.
    """

    function: Callable[..., Evaluation]
    params: Mapping[str, Param]
    paper_conditions: Callable[[Mapping[str, Any]], Sequence[str]] | None = None


def _healthy_and(key: str) -> Callable[[Mapping[str, Any]], Sequence[str]]:
    return lambda args: ("healthy", *args[key])


_CONDS = Param("conditions")
_TOL = Param("tolerance")

#: Decision rules by name (the ``rule`` field of ``claims.yaml``).
RULES: dict[str, Rule] = {
    "trend": Rule(
        trend,
        {
            "measure": Param("measure"),
            "conditions": _CONDS,
            "direction": Param("direction"),
            "digits": Param("int", 2),
            "unit": Param("text", ""),
        },
    ),
    "ratio_to_healthy": Rule(
        ratio_to_healthy,
        {"measure": Param("measure"), "conditions": _CONDS, "paper": Param("paper"), "tolerance": _TOL},
        paper_conditions=_healthy_and("conditions"),
    ),
    "mqi_values": Rule(
        mqi_values,
        {"family": Param("family"), "paper": Param("paper"), "tolerance": _TOL},
        paper_conditions=lambda args: ("healthy", *FAMILY_CONDITIONS[args["family"]]),
    ),
    "input_scaling": Rule(
        input_scaling,
        {
            "muscles": Param("muscles"),
            "conditions": _CONDS,
            "targets": Param("paper_numbers", length="conditions"),
            "phase_pct": Param("number"),
            "tolerance": _TOL,
        },
    ),
    "inputs_unchanged": Rule(
        inputs_unchanged,
        {"muscles": Param("muscles"), "conditions": _CONDS, "kinds": Param("kinds"), "tolerance": _TOL},
    ),
    "mean_activation_similar": Rule(
        mean_activation_similar, {"muscles": Param("muscles"), "conditions": _CONDS, "tolerance": _TOL}
    ),
    "coactivation_inputs": Rule(
        coactivation_inputs,
        {
            "conditions": _CONDS,
            "antagonist_targets": Param("paper_numbers", length="conditions"),
            "tolerance": _TOL,
        },
    ),
    "phase_shift_earlier": Rule(
        phase_shift_earlier,
        {
            "measure": Param("measure"),
            "conditions": _CONDS,
            "paper_range_pct": Param("paper_numbers", length=2),
            "slack_pct": Param("number"),
        },
    ),
    "not_returned_at_last": Rule(not_returned_at_last, {"conditions": _CONDS, "tolerance": _TOL}),
    "reduction_vs_healthy": Rule(
        reduction_vs_healthy,
        {
            "measure": Param("measure"),
            "condition": Param("condition"),
            "paper_reduction": Param("paper_number"),
            "proportional_reduction": Param("paper_number"),
            "tolerance": _TOL,
        },
    ),
    "lowered_then_raised": Rule(
        lowered_then_raised,
        {
            "measure": Param("measure"),
            "lowered": _CONDS,
            "raised": _CONDS,
            "digits": Param("int", 2),
            "unit": Param("text", ""),
        },
    ),
    "deviation_mid_flexion": Rule(
        deviation_mid_flexion, {"conditions": _CONDS, "start_pct": Param("number"), "tolerance": _TOL}
    ),
    "timing_shift": Rule(
        timing_shift,
        {"measure": Param("measure"), "conditions": _CONDS, "min_shift_pct": Param("number")},
    ),
    "lower_than_healthy": Rule(
        lower_than_healthy,
        {
            "measure": Param("measure"),
            "condition": Param("condition"),
            "digits": Param("int", 2),
            "unit": Param("text", ""),
        },
    ),
    "similar_then_constrained": Rule(
        similar_then_constrained,
        {
            "measure": Param("measure"),
            "label": Param("text"),
            "similar": _CONDS,
            "constrained": _CONDS,
            "tolerance": _TOL,
        },
    ),
    "below_mid_range": Rule(below_mid_range, {"measure": Param("measure"), "condition": Param("condition")}),
    "similar_to_healthy": Rule(
        similar_to_healthy,
        {"measure": Param("measure"), "conditions": _CONDS, "unit": Param("text", ""), "tolerance": _TOL},
    ),
    "largest_at_last": Rule(
        largest_at_last, {"measure": Param("measure"), "conditions": _CONDS, "unit": Param("text", "")}
    ),
    "tremor_oscillation_increasing": Rule(tremor_oscillation_increasing, {"conditions": _CONDS}),
    "kinematics_preserved_oscillation_up": Rule(
        kinematics_preserved_oscillation_up, {"conditions": _CONDS, "tolerance": _TOL}
    ),
    "periodic_kinematics": Rule(periodic_kinematics, {"conditions": _CONDS, "frequency_hz": Param("number")}),
    "moment_ratio_below_rom_ratio": Rule(moment_ratio_below_rom_ratio, {"condition": Param("condition")}),
    "moment_and_rom_lower": Rule(moment_and_rom_lower, {"condition": Param("condition")}),
    "moment_up_kinematics_preserved": Rule(
        moment_up_kinematics_preserved,
        {"condition": Param("condition"), "conditions": _CONDS, "tolerance": _TOL},
    ),
    "smaller_mqi_drop": Rule(
        smaller_mqi_drop,
        {"family": Param("family"), "than": Param("family"), "labels": Param("texts", length=2)},
    ),
    "mqi_drop_among_largest": Rule(mqi_drop_among_largest, {"family": Param("family"), "top": Param("int")}),
    "similar_mqi": Rule(
        similar_mqi,
        {
            "family": Param("family"),
            "condition": Param("condition"),
            "other_family": Param("family"),
            "other_condition": Param("condition"),
            "labels": Param("texts", length=2),
            "tolerance": _TOL,
        },
    ),
    "smallest_mqi_drop": Rule(smallest_mqi_drop, {"family": Param("family")}),
    "component_drives_drop": Rule(
        component_drives_drop, {"family": Param("family"), "component": Param("component")}
    ),
    "mqi_decreasing_in_every_family": Rule(mqi_decreasing_in_every_family, {}),
}

#: Kinds of rule arguments; ``paper_number(s)`` are numbers typed from the paper's text (the claim needs a
#: ``source``), ``paper`` says where published numbers come from (Table 3, Table 4 or the text).
PARAM_KINDS: tuple[str, ...] = tuple(
    "measure condition conditions family component tolerance direction muscles kinds number "
    "paper_number paper_numbers int text texts paper".split()
)
_PAPER_TABLES: dict[str, tuple[str, ...]] = {"table3": TABLE3_COLUMNS[1:], "table4": TABLE4_COLUMNS[2:]}
SCHEMA_PATH: Path = schema_path("claims")


class ClaimsFileError(ReferenceDataError):
    """``claims.yaml`` is malformed or names an unknown rule, argument or condition (message names the file,
    the claim id and the field)."""


@dataclass(frozen=True)
class Claim:
    """One claim of the paper, as loaded from ``claims.yaml`` (:func:`load_claims`).

    Attributes:
        claim_id: short id, e.g. ``"W1"``.
        section: paper section.
        kind: ``"quantitative"`` or ``"qualitative"``.
        text: the claim, quoted or closely paraphrased.
        paper_value: the paper's value(s) as text (display only).
        decision: how "reproduced" is decided, in words (the ``rule`` column of the comparison).
        rule: name of the decision rule in :data:`RULES`.
        args: the rule's arguments, checked and converted (published numbers resolved from the tables).
        source: section and quote of numbers typed from the paper's text, if any.
    """

    claim_id: str
    section: str
    kind: str
    text: str
    paper_value: str
    decision: str
    rule: str
    args: Mapping[str, Any]
    source: str | None = None

    def evaluate(self, results: _Results) -> Evaluation:
        """(our value as text, verdict) by the claim's rule."""
        return RULES[self.rule].function(results, **self.args)


class _Checker:
    """Checks and converts one claim's arguments; every error names the file, the claim id and the field."""

    def __init__(self, path: Path, claim_id: str, table3: pd.DataFrame, table4: pd.DataFrame) -> None:
        self.path, self.claim_id, self.table3, self.table4 = path, claim_id, table3, table4
        self.conditions = tuple(dict.fromkeys(table4["condition"]))
        self.needs_source: list[str] = []

    def error(self, field: str, problem: str) -> ClaimsFileError:
        return ClaimsFileError(f"{self.path}: claim {self.claim_id!r}, field {field!r}: {problem}")

    def condition(self, value: Any, field: str) -> str:
        if not isinstance(value, str) or value not in self.conditions:
            raise self.error(
                field, f"condition {value!r} is not in table4.csv (one of {list(self.conditions)})"
            )
        return value

    def number(self, value: Any, field: str) -> float:
        if isinstance(value, bool) or not isinstance(value, int | float) or not math.isfinite(value):
            raise self.error(field, f"expected a finite number, got {value!r}")
        return float(value)

    def items(self, value: Any, field: str) -> list[Any]:
        if not isinstance(value, list) or not value:
            raise self.error(field, f"expected a non-empty list, got {value!r}")
        return value

    def choice(self, value: Any, field: str, options: Sequence[str], what: str) -> str:
        if value not in options:
            raise self.error(field, f"unknown {what} {value!r}; expected one of {list(options)}")
        return value

    def convert(self, kind: str, value: Any, field: str) -> Any:
        if kind == "condition":
            return self.condition(value, field)
        if kind == "conditions":
            return tuple(self.condition(v, f"{field}[{i}]") for i, v in enumerate(self.items(value, field)))
        if kind == "family":
            return self.choice(value, field, tuple(FAMILY_CONDITIONS), "family")
        if kind == "component":
            return self.choice(value, field, COMPONENTS, "MQI component")
        if kind == "tolerance":
            return self.choice(value, field, [f.name for f in fields(ClaimTolerances)], "tolerance key")
        if kind == "direction":
            return self.choice(value, field, ("increasing", "decreasing"), "direction")
        if kind == "muscles":
            return _MUSCLE_GROUPS[self.choice(value, field, tuple(_MUSCLE_GROUPS), "muscle group")]
        if kind == "kinds":
            items = self.items(value, field)
            return tuple(
                self.choice(v, f"{field}[{i}]", ("peak", "mean"), "excitation kind")
                for i, v in enumerate(items)
            )
        if kind in ("number", "paper_number"):
            if kind == "paper_number":
                self.needs_source.append(field)
            return self.number(value, field)
        if kind == "paper_numbers":
            self.needs_source.append(field)
            return tuple(self.number(v, f"{field}[{i}]") for i, v in enumerate(self.items(value, field)))
        if kind == "int":
            if isinstance(value, bool) or not isinstance(value, int) or value < 0:
                raise self.error(field, f"expected a non-negative integer, got {value!r}")
            return value
        if kind in ("measure", "text"):
            if not isinstance(value, str) or (kind == "measure" and not value):
                raise self.error(
                    field, f"expected a {'non-empty ' if kind == 'measure' else ''}string, got {value!r}"
                )
            return value
        if kind == "texts":
            items = self.items(value, field)
            for i, v in enumerate(items):
                self.convert("text", v, f"{field}[{i}]")
            return tuple(items)
        if kind == "paper":
            return self.paper(value, field)
        raise AssertionError(f"unknown parameter kind {kind!r}")  # a registry bug, not a data error

    def paper(self, spec: Any, field: str) -> dict[str, float]:
        """Published numbers by condition, from Table 3, Table 4 (one family) or the text (``values``)."""
        if not isinstance(spec, Mapping) or ("table" in spec) == ("values" in spec):
            raise self.error(field, f"expected a mapping with either 'table' or 'values', got {spec!r}")
        if "values" in spec:
            extra = sorted(set(spec) - {"values"})
            if extra:
                raise self.error(f"{field}.{extra[0]}", "unknown key next to 'values'")
            values = spec["values"]
            if not isinstance(values, Mapping) or not values:
                raise self.error(f"{field}.values", f"expected a mapping condition -> number, got {values!r}")
            self.needs_source.append(f"{field}.values")
            return {
                self.condition(c, f"{field}.values"): self.number(v, f"{field}.values.{c}")
                for c, v in values.items()
            }
        table = self.choice(spec["table"], f"{field}.table", tuple(_PAPER_TABLES), "reference table")
        allowed = {"table", "column"} | ({"family"} if table == "table4" else set())
        extra = sorted(set(spec) - allowed)
        if extra:
            raise self.error(f"{field}.{extra[0]}", f"unknown key for {table} (expected {sorted(allowed)})")
        column = self.choice(spec.get("column"), f"{field}.column", _PAPER_TABLES[table], f"{table} column")
        rows = self.table3
        if table == "table4":
            family = self.choice(spec.get("family"), f"{field}.family", tuple(FAMILY_CONDITIONS), "family")
            rows = self.table4[self.table4["family"] == family]
        return {str(c): float(v) for c, v in zip(rows["condition"], rows[column], strict=True)}


def _schema_problem(error: Any, data: Any) -> tuple[str, str]:
    """(claim id or '-', field) of a jsonschema error on the claims file."""
    path = list(error.absolute_path)
    claim_id, field = "-", ".".join(str(p) for p in path) or "(top level)"
    if len(path) >= 2 and path[0] == "claims" and isinstance(path[1], int):
        item = data["claims"][path[1]]
        claim_id = str(item.get("id", f"#{path[1] + 1}")) if isinstance(item, Mapping) else f"#{path[1] + 1}"
        field = ".".join(str(p) for p in path[2:])
        if error.validator == "required":
            field = next((f for f in error.validator_value if f not in error.instance), field)
        elif error.validator == "additionalProperties":
            field = next((f for f in error.instance if f not in error.schema.get("properties", {})), field)
    return claim_id, field or "(entry)"


def load_claims(
    path: Path | None = None, *, table3: pd.DataFrame | None = None, table4: pd.DataFrame | None = None
) -> tuple[Claim, ...]:
    """The paper's claims from ``claims.yaml`` (default ``emgsim/data/reference/claims.yaml``), checked.

    The file is validated against ``emgsim/schemas/claims.schema.yaml``; then every claim's ``rule`` must
    be in :data:`RULES`, its ``args`` must be exactly that rule's parameters (required ones present, no
    unknown one), every condition must be a condition of Table 4, every tolerance key a field of
    :class:`ClaimTolerances`, and a claim with numbers typed from the text needs a ``source``. ``paper``
    arguments are resolved to numbers from Table 3 / Table 4 (``table3``, ``table4``; default
    :func:`emgsim.reference.load_table3` / ``load_table4``).

    Raises:
        ClaimsFileError: naming the file, the claim id and the field.
    """
    path = Path(path or reference_path("claims.yaml"))
    if not path.is_file():
        raise ClaimsFileError(f"{path}: claims file not found")
    data = read_yaml(path, what="claims file", error=ClaimsFileError)
    schema = load_bundled(SCHEMA_PATH.read_text(encoding="utf-8"))
    error = jsonschema.exceptions.best_match(jsonschema.Draft202012Validator(schema).iter_errors(data))
    if error is not None:
        claim_id, field = _schema_problem(error, data)
        raise ClaimsFileError(f"{path}: claim {claim_id!r}, field {field!r}: {error.message}")
    table3 = load_table3() if table3 is None else table3
    table4 = load_table4() if table4 is None else table4
    claims, seen = [], set()
    for item in data["claims"]:
        check = _Checker(path, item["id"], table3, table4)
        if item["id"] in seen:
            raise check.error("id", "duplicate claim id")
        seen.add(item["id"])
        rule = RULES.get(item["rule"])
        if rule is None:
            raise check.error("rule", f"unknown rule {item['rule']!r}; known rules: {sorted(RULES)}")
        raw = item.get("args") or {}
        unknown = sorted(set(raw) - set(rule.params))
        if unknown:
            raise check.error(
                f"args.{unknown[0]}",
                f"not an argument of rule {item['rule']!r} (expected {list(rule.params)})",
            )
        args: dict[str, Any] = {}
        for name, param in rule.params.items():
            if name not in raw:
                if param.default is _REQUIRED:
                    raise check.error(f"args.{name}", f"missing (rule {item['rule']!r} needs it)")
                args[name] = param.default
                continue
            args[name] = check.convert(param.kind, raw[name], f"args.{name}")
        for name, param in rule.params.items():
            if param.length is None:
                continue
            want = param.length if isinstance(param.length, int) else len(args[param.length])
            if len(args[name]) != want:
                raise check.error(f"args.{name}", f"expected {want} values, got {len(args[name])}")
        if rule.paper_conditions is not None:
            missing = [c for c in rule.paper_conditions(args) if c not in args["paper"]]
            if missing:
                raise check.error("args.paper", f"no published value for condition(s) {missing}")
        if check.needs_source and not item.get("source"):
            raise check.error(
                "source", f"required: {check.needs_source} hold numbers typed from the paper's text"
            )
        claims.append(
            Claim(
                claim_id=item["id"],
                section=item["section"],
                kind=item["kind"],
                text=item["text"],
                paper_value=item["paper_value"],
                decision=item["decision"],
                rule=item["rule"],
                args=args,
                source=item.get("source"),
            )
        )
    return tuple(claims)


def _one_row_per_scenario(outcomes: pd.DataFrame, participant_id: str) -> pd.DataFrame:
    """A participant's wide outcomes indexed by scenario; a scenario occurring twice is an error."""
    own = outcomes[outcomes["participant_id"] == participant_id]
    dup = own["scenario"][own["scenario"].duplicated()].unique().tolist()
    if dup:
        raise ValueError(
            f"outcomes: participant {participant_id!r} has more than one row for scenario(s) {dup}"
        )
    return own.set_index("scenario")


def compare_claims(
    outcomes: pd.DataFrame,
    scores: pd.DataFrame,
    *,
    participant_id: str,
    scenario_map: Mapping[str, str] | None = None,
    family_map: Mapping[str, str] | None = None,
    tolerances: ClaimTolerances | None = None,
    claims: Sequence[Claim] | None = None,
) -> pd.DataFrame:
    """Evaluate the paper's claims on one participant's results (the representative one, as in the paper).

    Args:
        outcomes: wide outcomes (``emgsim.study.outcomes.outcomes_wide``) with ``participant_id, scenario``
            and the measures; tidy input is pivoted.
        scores: MQI component scores (``emgsim.study.mqi.component_scores``) with an ``mqi`` column.
        participant_id: whose results to use.
        scenario_map: paper condition id -> our scenario id (default identity).
        family_map: paper family -> our family label (default identity).
        tolerances: decision rules (:class:`ClaimTolerances`).
        claims: the claims (default :func:`load_claims` of ``emgsim/data/reference/claims.yaml``).

    Returns:
        One row per claim: ``claim_id, section, kind, claim, paper_value, our_value, reproduced`` (``yes``,
        ``partial``, ``no`` or ``not evaluated`` when a needed result is missing, named in ``our_value``),
        ``rule``.
    """
    if "measure" in outcomes.columns:
        from emgsim.study.outcomes import outcomes_wide

        outcomes = outcomes_wide(outcomes)
    for name, table, cols in (
        ("outcomes", outcomes, ("participant_id", "scenario")),
        ("scores", scores, ("participant_id", "family", "scenario", "mqi")),
    ):
        missing = [c for c in cols if c not in table.columns]
        if missing:
            raise ValueError(f"compare_claims: {name} lacks column(s) {missing}")
    own = outcomes[outcomes["participant_id"] == participant_id]
    if own.empty:
        raise ValueError(f"compare_claims: no outcomes for participant {participant_id!r}")
    own_scores = scores[scores["participant_id"] == participant_id]
    results = _Results(
        outcomes=_one_row_per_scenario(own, participant_id),
        scores=own_scores.set_index(["family", "scenario"]),
        scenario_map=dict(scenario_map or {}),
        family_map=dict(family_map or {}),
        tol=tolerances or ClaimTolerances.from_mapping({}),
    )
    rows = []
    for claim in load_claims() if claims is None else claims:
        try:
            our_value, verdict = claim.evaluate(results)
        except _MissingData as exc:
            our_value, verdict = f"missing: {exc}", "not evaluated"
        rows.append(
            {
                "claim_id": claim.claim_id,
                "section": claim.section,
                "kind": claim.kind,
                "claim": claim.text,
                "paper_value": claim.paper_value,
                "our_value": our_value,
                "reproduced": verdict,
                "rule": claim.decision,
            }
        )
    return pd.DataFrame(rows)


def claims_side_by_side(by_mode: Mapping[str, pd.DataFrame]) -> pd.DataFrame:
    """One row per claim with the paper's value and, per excitation mode (in the given order), our value and
    verdict: ``claim_id, section, kind, claim, paper_value, {mode}_value, {mode}_reproduced ..., rule``.

    Raises:
        ValueError: no mode, or the modes' tables do not hold the same claims in the same order.
    """
    if not by_mode:
        raise ValueError("claims_side_by_side: no mode given")
    modes = list(by_mode)
    first = by_mode[modes[0]].reset_index(drop=True)
    out = first[["claim_id", "section", "kind", "claim", "paper_value"]].copy()
    for mode in modes:
        table = by_mode[mode].reset_index(drop=True)
        if list(table["claim_id"]) != list(first["claim_id"]):
            raise ValueError(f"claims_side_by_side: mode {mode!r} holds other claims than {modes[0]!r}")
        out[f"{mode}_value"] = table["our_value"]
        out[f"{mode}_reproduced"] = table["reproduced"]
    out["rule"] = first["rule"]
    return out


def _verdict_summary(verdicts: pd.Series) -> str:
    counts = verdicts.value_counts()
    order = ("yes", "partial", "no", "not evaluated")
    return ", ".join(f"{counts.get(k, 0)} {k}" for k in order)


def comparison_markdown_modes(table: pd.DataFrame, *, modes: Sequence[str], participant_id: str) -> str:
    """``results/paper/comparison.md``: per claim the paper's value and our value and verdict in every
    excitation mode side by side (:func:`claims_side_by_side`), with the verdict counts of each mode."""
    lines = [
        "# The paper's claims against our results, in both excitation modes",
        "",
        f"Participant {participant_id}; {len(table)} claims. Decision rules are in the `rule` column "
        "(thresholds from config `claims`); the model is never tuned per scenario.",
        "",
    ]
    for mode in modes:
        lines.append(f"- **{mode} mode**: {_verdict_summary(table[f'{mode}_reproduced'])}.")
    lines += [
        "",
        "Modes (config `excitation_mapping`): *paper* drives each muscle with its normalised envelope "
        "(paper §2.2-2.3); *calibrated* maps the envelope through the participant's fitted gain, shape "
        "factor "
        "and electromechanical delay (results/calibration/).",
        "",
        render_table(table, "md"),
    ]
    return "\n".join(lines)


def comparison_markdown(claims: pd.DataFrame, *, participant_id: str) -> str:
    """``results/paper/comparison.md``: the claims table with a summary count of verdicts."""
    counts = claims["reproduced"].value_counts()
    order = ("yes", "partial", "no", "not evaluated")
    summary = ", ".join(f"{counts.get(k, 0)} {k}" for k in order)
    lines = [
        "# The paper's claims against our results",
        "",
        f"Participant {participant_id}; {len(claims)} claims: {summary}. Decision rules are in the `rule` "
        "column (thresholds from config `claims`); the model is never tuned per scenario.",
        "",
        render_table(claims, "md"),
    ]
    return "\n".join(lines)
