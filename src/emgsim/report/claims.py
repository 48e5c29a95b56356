"""The paper's claims against our results (``results/paper/comparison.md``).

:func:`compare_claims` evaluates every quantitative and qualitative claim of the paper's §3 Results, §4 and §5
against our outcomes and MQI; :func:`comparison_markdown` renders the comparison. Pass ``scenario_map`` when
the pipeline names its scenarios differently from the paper's condition ids.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, fields

import numpy as np
import pandas as pd

from emgsim import EXTENSORS, FLEXORS
from emgsim.config import config_block
from emgsim.reference import FAMILY_CONDITIONS
from emgsim.report.render import render_table
from emgsim.study.mqi import (
    COMPONENTS,
)

# ----------------------------------------------------------------------------------------------------------
# claims of the paper against our results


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


@dataclass(frozen=True)
class Claim:
    """One claim of the paper.

    Attributes:
        claim_id: short id, e.g. ``"W1"``.
        section: paper section.
        kind: ``"quantitative"`` or ``"qualitative"``.
        text: the claim, quoted or closely paraphrased.
        paper_value: the paper's value(s) as text.
        rule: how "reproduced" is decided.
        evaluate: function of our results -> (our value, verdict).
    """

    claim_id: str
    section: str
    kind: str
    text: str
    paper_value: str
    rule: str
    evaluate: Callable[[_Results], Evaluation]


def _fmt(values: Sequence[float], digits: int = 2) -> str:
    return ", ".join(f"{v:.{digits}f}" for v in values)


def _monotone(values: np.ndarray, *, decreasing: bool) -> bool:
    d = np.diff(values)
    return bool(np.all(d < 0) if decreasing else np.all(d > 0))


def _ratio_claim(measure: str, conditions: Sequence[str], paper_ratios: Sequence[float], digits: int = 2):
    """Claim evaluator: our values relative to healthy against the paper's ratios."""

    def evaluate(r: _Results) -> Evaluation:
        base = r.value("healthy", measure)
        ours = r.values(conditions, measure) / base
        paper = np.asarray(paper_ratios)
        text = f"ratios to healthy {_fmt(ours)} (healthy {base:.{digits}f})"
        if np.all(np.abs(ours - paper) <= r.tol.ratio_abs):
            return text, "yes"
        same_direction = np.all(np.sign(ours - 1.0) == np.sign(paper - 1.0))
        return text, "partial" if same_direction else "no"

    return evaluate


def _trend_claim(measure: str, conditions: Sequence[str], *, decreasing: bool, include_healthy: bool = True):
    """Claim evaluator: strictly monotone across (healthy +) conditions."""

    def evaluate(r: _Results) -> Evaluation:
        seq = (["healthy"] if include_healthy else []) + list(conditions)
        values = r.values(seq, measure)
        ok = _monotone(values, decreasing=decreasing)
        if ok:
            return _fmt(values), "yes"
        overall = values[-1] < values[0] if decreasing else values[-1] > values[0]
        return _fmt(values), "partial" if overall else "no"

    return evaluate


def _mqi_values_claim(family: str, paper: Sequence[float]):
    def evaluate(r: _Results) -> Evaluation:
        ours = r.scores_of(family, ("healthy", *FAMILY_CONDITIONS[family]), "mqi")
        within = np.all(np.abs(ours - np.asarray(paper)) <= r.tol.mqi_points)
        ordered = _monotone(ours, decreasing=True)
        verdict = "yes" if within and ordered else ("partial" if ordered else "no")
        return _fmt(ours, 1), verdict

    return evaluate


def _family_drop(r: _Results, family: str) -> float:
    conds = ("healthy", *FAMILY_CONDITIONS[family])
    values = r.scores_of(family, conds, "mqi")
    return float(values[0] - values[-1])


def _eval_nonlinear_moment(r: _Results) -> Evaluation:
    ratio = r.value("weakness_20", "peak_moment_nm") / r.value("healthy", "peak_moment_nm")
    reduction = 1.0 - ratio
    verdict = "yes" if abs(reduction - 0.40) <= r.tol.ratio_abs else ("partial" if reduction > 0.20 else "no")
    return f"{100 * reduction:.1f} % reduction", verdict


def _eval_peak_phase_earlier(r: _Results) -> Evaluation:
    h = r.value("healthy", "peak_flexion_phase_pct")
    d = [h - r.value(c, "peak_flexion_phase_pct") for c in ("weakness_40", "weakness_60")]
    ok = all(5.0 - 0.5 <= x <= 8.0 + 0.5 for x in d)
    return f"{_fmt(d, 1)} % of cycle earlier", "yes" if ok else ("partial" if all(x > 0 for x in d) else "no")


def _eval_return(r: _Results) -> Evaluation:
    limit = r.tol.return_fraction_of_rom * r.value("healthy", "rom_deg")
    errs = r.values(("healthy", *FAMILY_CONDITIONS["weakness"]), "return_error_deg")
    not_returned = np.abs(errs) > limit
    text = f"return error {_fmt(errs, 1)} deg (limit {limit:.1f})"
    if not_returned[-1] and not not_returned[:-1].any():
        return text, "yes"
    return text, "partial" if not_returned[-1] else "no"


def _eval_coact_moment(r: _Results) -> Evaluation:
    seq = ("healthy", *FAMILY_CONDITIONS["coactivation"])
    v = r.values(seq, "peak_moment_nm")
    ok = v[1] < v[0] < v[2] < v[3]
    higher = v[2] > v[0] and v[3] > v[0]
    return _fmt(v, 1) + " N m", "yes" if ok else ("partial" if higher else "no")


def _eval_severe_earlier(r: _Results) -> Evaluation:
    h, s = r.value("healthy", "time_to_peak_flexion_s"), r.value("severe", "time_to_peak_flexion_s")
    return f"{h:.3f} -> {s:.3f} s", "yes" if s < h else "no"


def _eval_rom_constrained(r: _Results) -> Evaluation:
    ratios = r.values(FAMILY_CONDITIONS["spasticity"], "rom_deg") / r.value("healthy", "rom_deg")
    mild_ok = abs(ratios[0] - 1.0) <= r.tol.ratio_abs
    constrained = ratios[1] < 1.0 - r.tol.ratio_abs and ratios[2] < 1.0 - r.tol.ratio_abs
    verdict = "yes" if mild_ok and constrained else ("partial" if constrained else "no")
    return f"ROM ratios mild/moderate/severe {_fmt(ratios)}", verdict


def _eval_severe_mid_range(r: _Results) -> Evaluation:
    healthy_peak = r.value("healthy", "peak_flexion_deg")
    severe = r.value("severe", "peak_flexion_deg")
    return (
        f"{severe:.1f} deg vs mid-range {healthy_peak / 2:.1f} deg",
        "yes" if severe < healthy_peak / 2 else "no",
    )


def _eval_tremor_phase(r: _Results) -> Evaluation:
    v = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "peak_flexion_phase_pct")
    ok = float(np.max(np.abs(v - v[0]))) <= r.tol.phase_pct
    return _fmt(v, 1) + " % of cycle", "yes" if ok else "no"


def _eval_tremor_peak_flexion(r: _Results) -> Evaluation:
    v = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "peak_flexion_deg")
    largest = int(np.argmax(v)) == len(v) - 1
    verdict = "yes" if largest and _monotone(v, decreasing=False) else ("partial" if largest else "no")
    return _fmt(v, 1) + " deg", verdict


def _eval_tremor_oscillation(r: _Results) -> Evaluation:
    v = r.values(FAMILY_CONDITIONS["tremor"], "tremor_moment_amplitude_nm")
    oi = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "oscillation_index")
    ok = _monotone(v, decreasing=False) and _monotone(oi, decreasing=False)
    return f"tremor moment amplitude {_fmt(v)} N m; OI {_fmt(oi, 3)}", "yes" if ok else (
        "partial" if v[-1] > v[0] else "no"
    )


def _eval_tremor_moment_timing(r: _Results) -> Evaluation:
    v = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "peak_moment_phase_pct")
    shift = abs(v[-1] - v[0])
    return f"{_fmt(v, 1)} % of cycle", "yes" if shift > 1.0 else "no"


def _eval_tremor_dissociation(r: _Results) -> Evaluation:
    corr = r.values(FAMILY_CONDITIONS["tremor"], "angle_correlation")
    oi = r.values(("healthy", *FAMILY_CONDITIONS["tremor"]), "oscillation_index")
    kin_ok = bool(np.all(corr >= r.tol.preserved_correlation))
    osc_ok = bool(oi[-1] > oi[0])
    text = f"angle r {_fmt(corr, 3)}; OI {oi[0]:.3f} -> {oi[-1]:.3f}"
    return text, "yes" if kin_ok and osc_ok else ("partial" if kin_ok or osc_ok else "no")


def _eval_spasticity_moment_vs_rom(r: _Results) -> Evaluation:
    m = r.value("severe", "peak_moment_nm") / r.value("healthy", "peak_moment_nm")
    rom = r.value("severe", "rom_deg") / r.value("healthy", "rom_deg")
    return f"moment ratio {m:.2f}, ROM ratio {rom:.2f}", "yes" if m < rom else "no"


def _eval_coact_preserved_kinematics(r: _Results) -> Evaluation:
    moments = r.values(("healthy", "coactivation_3"), "peak_moment_nm")
    corr = r.values(FAMILY_CONDITIONS["coactivation"], "angle_correlation")
    up = moments[1] > moments[0]
    kin = bool(np.all(corr >= r.tol.preserved_correlation))
    text = f"peak moment {moments[0]:.1f} -> {moments[1]:.1f} N m; angle r {_fmt(corr, 3)}"
    return text, "yes" if up and kin else ("partial" if up or kin else "no")


def _eval_weakness_conclusion(r: _Results) -> Evaluation:
    m = r.values(("healthy", "weakness_60"), "peak_moment_nm")
    rom = r.values(("healthy", "weakness_60"), "rom_deg")
    ok_m, ok_r = m[1] < m[0], rom[1] < rom[0]
    return f"peak moment {_fmt(m, 1)} N m; ROM {_fmt(rom, 1)} deg", "yes" if ok_m and ok_r else (
        "partial" if ok_m or ok_r else "no"
    )


def _eval_coact_less_steep(r: _Results) -> Evaluation:
    c, w = _family_drop(r, "coactivation"), _family_drop(r, "weakness")
    return f"MQI drop co-activation {c:.1f} vs weakness {w:.1f}", "yes" if c < w else "no"


def _eval_spasticity_large_drop(r: _Results) -> Evaluation:
    drops = {f: _family_drop(r, f) for f in FAMILY_CONDITIONS}
    order = sorted(drops, key=drops.get, reverse=True)
    text = "MQI drops " + ", ".join(f"{f} {drops[f]:.1f}" for f in order)
    return text, "yes" if order.index("spasticity") <= 1 else "no"


def _eval_severe_similar(r: _Results) -> Evaluation:
    s, w = r.score("spasticity", "severe", "mqi"), r.score("weakness", "weakness_60", "mqi")
    return f"severe spasticity {s:.1f} vs weakness -60 % {w:.1f}", (
        "yes" if abs(s - w) <= r.tol.similar_mqi_points else "no"
    )


def _eval_tremor_smallest(r: _Results) -> Evaluation:
    drops = {f: _family_drop(r, f) for f in FAMILY_CONDITIONS}
    smallest = min(drops, key=drops.get)
    return "MQI drops " + ", ".join(f"{f} {v:.1f}" for f, v in drops.items()), (
        "yes" if smallest == "tremor" else "no"
    )


def _eval_tremor_stability_driven(r: _Results) -> Evaluation:
    cond = FAMILY_CONDITIONS["tremor"][-1]
    drops = {
        c: r.score("tremor", "healthy", f"{c}_score") - r.score("tremor", cond, f"{c}_score")
        for c in COMPONENTS
    }
    biggest = max(drops, key=drops.get)
    return "score drops " + ", ".join(f"{c} {v:.3f}" for c, v in drops.items()), (
        "yes" if biggest == "stability" else "no"
    )


def _eval_severity_differentiation(r: _Results) -> Evaluation:
    ok = []
    for family, conds in FAMILY_CONDITIONS.items():
        ok.append(_monotone(r.scores_of(family, ("healthy", *conds), "mqi"), decreasing=True))
    n = sum(ok)
    return f"MQI strictly decreasing with severity in {n} of {len(ok)} families", (
        "yes" if n == len(ok) else ("partial" if n else "no")
    )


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


def _eval_weakness_inputs(r: _Results) -> Evaluation:
    flexors = _driven(r, FLEXORS)
    ratios = _excitation_ratios(r, flexors, _W, "peak")
    target = np.array([0.8, 0.6, 0.4])
    phase = np.array(
        [[r.value(c, f"{m}_peak_excitation_phase_pct") for c in ("healthy", *_W)] for m in flexors]
    )
    scaled = bool(np.all(np.abs(ratios - target) <= r.tol.input_ratio_abs))
    timed = bool(np.all(np.abs(phase - phase[:, :1]) <= 1.0))
    text = "; ".join(f"{m} peak ratios {_fmt(row)}" for m, row in zip(flexors, ratios, strict=True))
    return text, "yes" if scaled and timed else ("partial" if scaled or timed else "no")


def _eval_weakness_antagonist(r: _Results) -> Evaluation:
    ext = _driven(r, EXTENSORS)
    ratios = np.concatenate([_excitation_ratios(r, ext, _W, k).ravel() for k in ("peak", "mean")])
    ok = bool(np.all(np.abs(ratios - 1.0) <= r.tol.input_ratio_abs))
    return f"{', '.join(ext)} peak/mean ratios {_fmt(ratios)}", "yes" if ok else "no"


def _eval_coact_inputs(r: _Results) -> Evaluation:
    flexors, ext = _driven(r, FLEXORS), _driven(r, EXTENSORS)
    f_ratios = _excitation_ratios(r, flexors, _C, "peak")
    e_ratios = _excitation_ratios(r, ext, _C, "peak")
    f_ok = bool(np.all(np.abs(f_ratios - 1.0) <= r.tol.input_ratio_abs))
    e_ok = bool(np.all(np.abs(e_ratios - np.array([1.2, 1.4, 1.6])) <= r.tol.input_ratio_abs))
    text = f"flexor peak ratios {_fmt(f_ratios.ravel())}; extensor {_fmt(e_ratios.ravel())}"
    return text, "yes" if f_ok and e_ok else ("partial" if f_ok else "no")


def _eval_coact_deviation_location(r: _Results) -> Evaluation:
    peak_phase = r.value("healthy", "peak_flexion_phase_pct")
    where = r.values(_C, "angle_max_deviation_phase_pct")
    size = r.values(_C, "angle_max_deviation_deg")
    ends = r.values(_C, "angle_end_deviation_deg")
    mid = bool(np.all((where >= 10.0) & (where <= peak_phase)))
    small_ends = bool(np.all(ends < r.tol.end_deviation_fraction * size))
    text = (
        f"largest deviation at {_fmt(where, 0)} % (flexion phase ends {peak_phase:.0f} %); "
        f"ends {_fmt(ends, 1)} deg"
    )
    return text, "yes" if mid and small_ends else ("partial" if mid or small_ends else "no")


def _eval_coact_moment_timing(r: _Results) -> Evaluation:
    v = r.values(("healthy", *_C), "peak_moment_phase_pct")
    return f"{_fmt(v, 1)} % of cycle", "yes" if abs(v[-1] - v[0]) > 1.0 else "no"


def _eval_spasticity_duration(r: _Results) -> Evaluation:
    v = r.values(("healthy", *_S), "half_peak_moment_duration_s")
    ok = _monotone(v, decreasing=True)
    return _fmt(v, 3) + " s", "yes" if ok else ("partial" if v[-1] < v[0] else "no")


def _eval_tremor_mean_activation(r: _Results) -> Evaluation:
    muscles = _driven(r, (*FLEXORS, *EXTENSORS))
    ratios = _excitation_ratios(r, muscles, _T, "mean")
    ok = bool(np.all(np.abs(ratios - 1.0) <= r.tol.ratio_abs))
    return f"mean excitation ratios {_fmt(ratios.ravel())}", "yes" if ok else "no"


def _eval_tremor_kinematic_oscillation(r: _Results) -> Evaluation:
    fa = r.values(_T, "tremor_angle_frequency_hz")
    fm = r.values(_T, "tremor_moment_frequency_hz")
    amp = r.values(_T, "tremor_angle_amplitude_deg")
    periodic = bool(np.all(np.abs(fa - fm) <= 0.2))
    growing = _monotone(amp, decreasing=False)
    text = f"angle oscillation {_fmt(amp, 3)} deg at {_fmt(fa)} Hz (moment {_fmt(fm)} Hz)"
    return text, "yes" if periodic and growing else ("partial" if periodic else "no")


_W = FAMILY_CONDITIONS["weakness"]
_C = FAMILY_CONDITIONS["coactivation"]
_S = FAMILY_CONDITIONS["spasticity"]
_T = FAMILY_CONDITIONS["tremor"]

#: Every evaluable claim of the paper's §3 Results, §4 Discussion (result statements) and §5 Conclusions.
CLAIMS: tuple[Claim, ...] = (
    Claim(
        "A1",
        "§3.1",
        "qualitative",
        "Weakness scaled flexor activation by -20/-40/-60 % with unchanged timing",
        "proportional, same timing",
        "flexor peak excitation ratios within input_ratio_abs of 0.8/0.6/0.4, peak phase within 1 %",
        _eval_weakness_inputs,
    ),
    Claim(
        "A2",
        "§3.1",
        "qualitative",
        "Antagonist activation showed no relevant differences between weakness conditions",
        "no difference",
        "extensor peak and mean excitation ratios within input_ratio_abs of 1",
        _eval_weakness_antagonist,
    ),
    Claim(
        "W1",
        "§3.1.1",
        "qualitative",
        "Maximum elbow flexion decreased monotonically with weakness",
        "85.2, 64.8, 53.7, 43.7 deg",
        "strictly decreasing (partial: lower at -60 % only)",
        _trend_claim("peak_flexion_deg", _W, decreasing=True),
    ),
    Claim(
        "W2",
        "§3.1.1",
        "quantitative",
        "Peak flexion 85.2 -> 64.8, 53.7, 43.7 deg (Table 3)",
        "ratios 0.76, 0.63, 0.51",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_flexion_deg", _W, (64.83 / 85.18, 53.67 / 85.18, 43.69 / 85.18)),
    ),
    Claim(
        "W3",
        "§3.1.1",
        "qualitative",
        "Time to maximum flexion progressively decreased with weakness",
        "1.319, 1.233, 1.103, 0.793 s",
        "strictly decreasing",
        _trend_claim("time_to_peak_flexion_s", _W, decreasing=True),
    ),
    Claim(
        "W4",
        "§3.1.1",
        "quantitative",
        "Flexion peak 5-8 % (of the cycle) earlier at -40 % and -60 %",
        "5-8 %",
        "both shifts within 4.5-8.5 % of the cycle",
        _eval_peak_phase_earlier,
    ),
    Claim(
        "W5",
        "§3.1.1",
        "qualitative",
        "Full return to the starting position not achieved at -60 % only",
        "not returned at -60 %",
        "|final - initial angle| > return_fraction_of_rom x healthy ROM",
        _eval_return,
    ),
    Claim(
        "W6",
        "§3.1.2",
        "quantitative",
        "A 20 % activation reduction gave ~40 % lower peak moment (nonlinear)",
        "40 %",
        "reduction within ratio_abs of 40 % (partial: more than proportional, > 20 %)",
        _eval_nonlinear_moment,
    ),
    Claim(
        "W7",
        "§3.1.2",
        "quantitative",
        "Peak net moment 74.4 -> 44.4, 30.1, 17.4 N m",
        "ratios 0.60, 0.40, 0.23",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_moment_nm", _W, (44.43 / 74.41, 30.07 / 74.41, 17.38 / 74.41)),
    ),
    Claim(
        "W8",
        "§3.1.2",
        "qualitative",
        "Time to peak net moment shifts earlier with weakness (1.34 -> 0.85 s)",
        "1.34 s -> 0.85 s",
        "strictly decreasing",
        _trend_claim("time_to_peak_moment_s", _W, decreasing=True),
    ),
    Claim(
        "A3",
        "§3.2",
        "qualitative",
        "Co-activation: agonist activation identical, triceps +20/+40/+60 %",
        "flexors unchanged; triceps 1.2/1.4/1.6",
        "ratios within input_ratio_abs (partial: flexors unchanged only)",
        _eval_coact_inputs,
    ),
    Claim(
        "C1",
        "§3.2",
        "qualitative",
        "Co-activation progressively enlarged flexion excursion (largest at +60 %)",
        "increasing ROM",
        "ROM strictly increasing",
        _trend_claim("rom_deg", _C, decreasing=False),
    ),
    Claim(
        "C2",
        "§3.2",
        "qualitative",
        "Co-activation raised peak moment at +40/+60 %, lowered it at +20 %",
        "74.4; 68.7, 104.9, 117.6 N m",
        "+20 % < healthy < +40 % < +60 % (partial: +40/+60 % above healthy)",
        _eval_coact_moment,
    ),
    Claim(
        "C3",
        "§3.2",
        "quantitative",
        "Peak moment at +40 % and +60 %: 104.9 and 117.6 N m",
        "ratios 1.41, 1.58",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_moment_nm", _C[1:], (104.9 / 74.4, 117.6 / 74.4)),
    ),
    Claim(
        "C4",
        "§3.2",
        "qualitative",
        "Co-activation: minimal differences at initiation/termination, largest in mid-flexion",
        "largest mid-flexion",
        "largest angle deviation between 10 % and the healthy peak-flexion phase; "
        "end deviation < end_deviation_fraction x largest",
        _eval_coact_deviation_location,
    ),
    Claim(
        "C5",
        "abstract",
        "qualitative",
        "Increased co-activation altered joint moment timing",
        "altered timing",
        "|peak-moment phase shift| at +60 % > 1 % of cycle",
        _eval_coact_moment_timing,
    ),
    Claim(
        "S1",
        "§3.3",
        "qualitative",
        "Peak flexion decreased progressively with spasticity severity",
        "decreasing",
        "strictly decreasing",
        _trend_claim("peak_flexion_deg", _S, decreasing=True),
    ),
    Claim(
        "S2",
        "§3.3",
        "qualitative",
        "Earlier peak flexion in severe spasticity",
        "earlier",
        "time to peak flexion severe < healthy",
        _eval_severe_earlier,
    ),
    Claim(
        "S3",
        "§3.3",
        "qualitative",
        "Mild spasticity similar to healthy; moderate/severe constrained ROM",
        "mild ~ healthy",
        "mild ROM ratio within ratio_abs of 1, moderate/severe below 1 - ratio_abs",
        _eval_rom_constrained,
    ),
    Claim(
        "S4",
        "§3.3",
        "qualitative",
        "Severe spasticity: the elbow did not reach mid-range flexion",
        "< mid-range",
        "severe peak flexion < half the healthy peak",
        _eval_severe_mid_range,
    ),
    Claim(
        "S5",
        "§3.3",
        "qualitative",
        "Peak net moment decreased monotonically with spasticity severity",
        "76.5, 67.5, 48.4, 19.4 N m",
        "strictly decreasing",
        _trend_claim("peak_moment_nm", _S, decreasing=True),
    ),
    Claim(
        "S6",
        "§3.3/Table 4",
        "quantitative",
        "Spasticity peak moments 67.5, 48.4, 19.4 N m",
        "ratios 0.88, 0.63, 0.25",
        "ratios to healthy within ratio_abs",
        _ratio_claim("peak_moment_nm", _S, (67.47 / 76.48, 48.40 / 76.48, 19.41 / 76.48)),
    ),
    Claim(
        "S7",
        "§3.3",
        "qualitative",
        "Spasticity: shorter durations of elevated flexion moment",
        "shorter",
        "time at or above half the own peak moment strictly decreasing",
        _eval_spasticity_duration,
    ),
    Claim(
        "A4",
        "§3.4",
        "qualitative",
        "Tremor: mean activation level similar in all conditions",
        "similar",
        "mean excitation ratios to healthy within ratio_abs of 1",
        _eval_tremor_mean_activation,
    ),
    Claim(
        "T1",
        "§3.4.1",
        "qualitative",
        "Tremor: peak flexion at similar phases of the cycle",
        "similar",
        "all within phase_pct of healthy",
        _eval_tremor_phase,
    ),
    Claim(
        "T2",
        "§3.4.1",
        "qualitative",
        "Higher peak flexion at higher tremor, largest at 60 %",
        "increasing",
        "strictly increasing (partial: largest at 60 %)",
        _eval_tremor_peak_flexion,
    ),
    Claim(
        "T3",
        "§3.4.2",
        "qualitative",
        "Peak net moment increased progressively from healthy to tremor 60 %",
        "74.41, 74.44, 77.17, 81.50 N m",
        "strictly increasing",
        _trend_claim("peak_moment_nm", _T, decreasing=False),
    ),
    Claim(
        "T4",
        "§3.4.2",
        "qualitative",
        "Oscillatory moment fluctuations increased with tremor intensity",
        "increasing",
        "tremor amplitude and OI strictly increasing",
        _eval_tremor_oscillation,
    ),
    Claim(
        "T5",
        "§3.4.2",
        "qualitative",
        "Timing of the peak net moment shifted with tremor severity",
        "shift",
        "|peak-moment phase shift| at 60 % > 1 % of cycle",
        _eval_tremor_moment_timing,
    ),
    Claim(
        "T6",
        "§4/§5",
        "qualitative",
        "Tremor keeps angle trajectories near healthy while moments oscillate",
        "kinematics preserved",
        "angle r >= preserved_correlation and OI above healthy",
        _eval_tremor_dissociation,
    ),
    Claim(
        "T7",
        "abstract",
        "qualitative",
        "Tremor generated periodic fluctuations in joint kinematics",
        "periodic",
        "angle oscillates at the moment's tremor frequency (within 0.2 Hz), amplitude increasing",
        _eval_tremor_kinematic_oscillation,
    ),
    Claim(
        "D1",
        "§4",
        "qualitative",
        "Severe spasticity: peak moment decreased proportionally more than ROM",
        "moment 0.25 vs kinematic 0.54 (Table 4)",
        "moment ratio < ROM ratio",
        _eval_spasticity_moment_vs_rom,
    ),
    Claim(
        "D2",
        "§5",
        "qualitative",
        "Weakness reduced joint moment generation and movement amplitude",
        "both reduced",
        "peak moment and ROM lower at -60 %",
        _eval_weakness_conclusion,
    ),
    Claim(
        "D3",
        "§5",
        "qualitative",
        "Co-activation increased net moments with relatively preserved kinematics",
        "moment up, kinematics preserved",
        "peak moment up at +60 %, angle r >= preserved_correlation",
        _eval_coact_preserved_kinematics,
    ),
    Claim(
        "M1",
        "§3.5.1",
        "quantitative",
        "Weakness MQI ~79 -> 55, 44, 34",
        "79, 55, 44, 34",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("weakness", (79, 55, 44, 34)),
    ),
    Claim(
        "M2",
        "§3.5.2",
        "quantitative",
        "Co-activation MQI ~76 -> 69, 58, 52",
        "76, 69, 58, 52",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("coactivation", (76, 69, 58, 52)),
    ),
    Claim(
        "M3",
        "§3.5.2",
        "qualitative",
        "Co-activation MQI decline less steep than weakness",
        "24.8 vs 45.5 points (Table 4)",
        "MQI drop (healthy - level 3) smaller than weakness (healthy - 60 %)",
        _eval_coact_less_steep,
    ),
    Claim(
        "M4",
        "§3.5.3",
        "quantitative",
        "Spasticity MQI 76 -> 69, 55, 33",
        "76, 69, 55, 33",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("spasticity", (76, 69, 55, 33)),
    ),
    Claim(
        "M5",
        "§3.5.3",
        "qualitative",
        "Spasticity showed one of the largest MQI decreases",
        "43.7 points",
        "spasticity drop among the two largest families",
        _eval_spasticity_large_drop,
    ),
    Claim(
        "M6",
        "§3.5.3",
        "qualitative",
        "Severe spasticity MQI similar to severe weakness",
        "32.7 vs 33.6",
        "within similar_mqi_points",
        _eval_severe_similar,
    ),
    Claim(
        "M7",
        "§3.5.4",
        "quantitative",
        "Tremor MQI ~75 -> 74, 71, 66",
        "75, 74, 71, 66",
        "within mqi_points and strictly decreasing (partial: decreasing)",
        _mqi_values_claim("tremor", (75, 74, 71, 66)),
    ),
    Claim(
        "M8",
        "§3.5.4",
        "qualitative",
        "Tremor had the smallest MQI decrease",
        "9.2 points",
        "tremor has the smallest family drop",
        _eval_tremor_smallest,
    ),
    Claim(
        "M9",
        "§3.5.4",
        "qualitative",
        "Tremor MQI decrease primarily driven by the stability component",
        "stability",
        "stability score has the largest drop at tremor 60 %",
        _eval_tremor_stability_driven,
    ),
    Claim(
        "M10",
        "§5/abstract",
        "qualitative",
        "The MQI differentiated severity levels within each mechanism",
        "all families decreasing",
        "MQI strictly decreasing with severity in every family",
        _eval_severity_differentiation,
    ),
)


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
        outcomes: wide outcomes (``emgsim.study.outcomes.outcomes_wide``) with ``participant_id, scenario`` and the
            measures; tidy input is pivoted.
        scores: MQI component scores (``emgsim.study.mqi.component_scores``) with an ``mqi`` column.
        participant_id: whose results to use.
        scenario_map: paper condition id -> our scenario id (default identity).
        family_map: paper family -> our family label (default identity).
        tolerances: decision rules (:class:`ClaimTolerances`).
        claims: the claims (default :data:`CLAIMS`).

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
    for claim in CLAIMS if claims is None else claims:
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
                "rule": claim.rule,
            }
        )
    return pd.DataFrame(rows)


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
