"""Movement Quality Index (paper §2.7, §3.5, Table 4).

The paper defines the MQI only in words: kinematic, kinetic (moment) and stability components, each
normalised to a unitless scale, aggregated with equal weights on 0-100. Table 4 lists the component scores,
and its numbers pin the two component formulas down (verified in ``emgsim.report.audit.audit_table4`` and
``tests/test_mqi.py``):

* moment score ``= 1 - |M_peak / M_peak,healthy - 1|`` (symmetric: a peak moment 40 % above healthy scores
  as low as one 40 % below it, which is why the co-activation rows score < 1 with *higher* moments);
* stability score ``= 1 - OI / max(OI within the family)`` (the family includes its healthy row, so the
  least stable condition of each family scores exactly 0 and the healthy score depends on the family).

The kinematic score is not defined by the paper and cannot be reproduced from its published numbers (see
``emgsim.report.audit.kinematic_candidates``). Our default, ``rom_ratio``, is the same symmetric form applied
to the elbow range of motion: ``1 - |ROM / ROM_healthy - 1|``. Reasons: ROM is the first outcome of §2.5 and
the quantity of Fig. 3; the symmetric form matches the moment score, and it explains the paper's Table 4
pattern that co-activation and tremor *increase* flexion excursion (§3.2, §3.4.1) yet lower the kinematic
score.

Scores are not clipped: a peak moment more than twice the healthy one gives a negative moment score, which
then shows up in the MQI rather than being hidden.

Weights: ``equal`` is what the paper's text states (§2.7, §4); ``table4`` are the weights implied by the
published Table 4 columns, estimated by least squares with the constraint that they sum to 1
(:func:`fit_table4_weights`). The published MQI values do *not* follow equal weighting (they are 4-8 points
above it); see the paper audit.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
import pandas as pd

__all__ = [
    "COMPONENTS",
    "KINEMATIC_METHODS",
    "SCORE_COLUMNS",
    "STABILITY_METHODS",
    "WeightFit",
    "component_scores",
    "fit_table4_weights",
    "mqi",
    "ranking_stability",
    "ratio_score",
    "resolve_weights",
    "stability_scores",
    "weight_sensitivity",
]

#: MQI components, in the paper's order (§2.7, Table 4).
COMPONENTS: tuple[str, ...] = ("kinematic", "moment", "stability")
#: Column names of the component scores.
SCORE_COLUMNS: tuple[str, ...] = tuple(f"{c}_score" for c in COMPONENTS)
#: Kinematic-score methods -> the outcome measure they read.
KINEMATIC_METHODS: dict[str, str] = {
    "rom_ratio": "rom_deg",  # 1 - |ROM / ROM_healthy - 1| (default; module docstring)
    "peak_flexion_ratio": "peak_flexion_deg",  # 1 - |peak / peak_healthy - 1|
    "angle_correlation": "angle_correlation",  # Pearson r of the time-normalised angle with healthy (§2.8)
}
#: Stability-score methods.
STABILITY_METHODS: tuple[str, ...] = (
    "family_max",  # 1 - OI / max(OI in family): reproduces Table 4 (default)
    "baseline_ratio",  # min(1, OI_healthy / OI): independent of which other scenarios are in the family
)


def ratio_score(value: np.ndarray | float, reference: np.ndarray | float) -> np.ndarray:
    """Symmetric ratio score ``1 - |value / reference - 1|`` (1 = equal to the reference; not clipped).

    Args:
        value: the scenario's measure (any unit).
        reference: the same measure of the healthy baseline (same unit, non-zero).

    Returns:
        The score (dimensionless), element-wise.

    Example:
        >>> float(ratio_score(44.43, 74.41))  # Table 4, weakness -20 %: published 0.60
        0.5970971643596291
        >>> float(ratio_score(105.02, 74.41))  # co-activation level 2: published 0.59
        0.5886305604085473
    """
    v = np.asarray(value, dtype=float)
    r = np.asarray(reference, dtype=float)
    if np.any(r == 0) or not np.all(np.isfinite(r)):
        raise ValueError(f"ratio_score: the healthy reference must be finite and non-zero, got {reference}")
    return 1.0 - np.abs(v / r - 1.0)


def stability_scores(oi: np.ndarray, *, baseline_oi: float, method: str = "family_max") -> np.ndarray:
    """Stability scores of one family from its oscillation indices.

    Args:
        oi: oscillation index of each condition of the family, healthy included (dimensionless, >= 0).
        baseline_oi: the healthy condition's oscillation index.
        method: one of :data:`STABILITY_METHODS`.

    Returns:
        Scores (dimensionless) in the order of ``oi``.
    """
    x = np.asarray(oi, dtype=float)
    if not np.all(np.isfinite(x)) or np.any(x < 0):
        raise ValueError(f"stability_scores: oscillation indices must be finite and >= 0, got {x.tolist()}")
    if method == "family_max":
        top = float(np.max(x))
        if top == 0:
            raise ValueError("stability_scores: every oscillation index of the family is 0 (score undefined)")
        return 1.0 - x / top
    if method == "baseline_ratio":
        if baseline_oi <= 0:
            raise ValueError(f"stability_scores: baseline oscillation index must be > 0, got {baseline_oi}")
        return np.minimum(1.0, baseline_oi / np.where(x > 0, x, np.inf))
    raise ValueError(f"stability method {method!r} unknown; expected one of {STABILITY_METHODS}")


def _wide(outcomes: pd.DataFrame) -> pd.DataFrame:
    """Wide outcomes (one row per participant x scenario) from tidy or wide input."""
    if "measure" in outcomes.columns:
        from emgsim.study.outcomes import outcomes_wide

        return outcomes_wide(outcomes)
    return outcomes


def component_scores(
    outcomes: pd.DataFrame,
    *,
    baseline_scenario: str = "healthy",
    baseline_family: str = "baseline",
    kinematic_method: str = "rom_ratio",
    stability_method: str = "family_max",
) -> pd.DataFrame:
    """MQI component scores per participant, family and scenario (§2.7, Table 4).

    Each family (every ``family`` value except ``baseline_family``) is scored together with the
    participant's healthy baseline, which is repeated as the family's first row, as in Table 4.

    Args:
        outcomes: tidy table of ``emgsim.study.outcomes.outcomes_table`` or its wide form; needs the measures
            ``peak_moment_nm``, ``oscillation_index`` and the kinematic method's measure.
        baseline_scenario: scenario id of the healthy baseline.
        baseline_family: family label of the baseline rows.
        kinematic_method: one of :data:`KINEMATIC_METHODS`.
        stability_method: one of :data:`STABILITY_METHODS`.

    Returns:
        Columns ``participant_id, family, scenario, kinematic_score, moment_score, stability_score,
        peak_moment_nm, oscillation_index, kinematic_measure, kinematic_value``, one row per participant x
        family x condition, ordered by participant, family (first appearance) and condition (baseline first).
    """
    if kinematic_method not in KINEMATIC_METHODS:
        raise ValueError(
            f"kinematic method {kinematic_method!r} unknown; expected one of {list(KINEMATIC_METHODS)}"
        )
    if stability_method not in STABILITY_METHODS:
        raise ValueError(
            f"stability method {stability_method!r} unknown; expected one of {STABILITY_METHODS}"
        )
    wide = _wide(outcomes)
    kin_measure = KINEMATIC_METHODS[kinematic_method]
    needed = ["participant_id", "family", "scenario", "peak_moment_nm", "oscillation_index", kin_measure]
    missing = [c for c in needed if c not in wide.columns]
    if missing:
        raise ValueError(f"component_scores: outcomes lack measure(s) {missing}")
    families = [f for f in dict.fromkeys(wide["family"]) if f != baseline_family]
    rows = []
    for participant in sorted(set(wide["participant_id"])):
        own = wide[wide["participant_id"] == participant]
        base = own[own["scenario"] == baseline_scenario]
        if len(base) != 1:
            raise ValueError(
                f"component_scores: participant {participant!r} has {len(base)} rows of baseline "
                f"{baseline_scenario!r}; expected exactly 1"
            )
        base_row = base.iloc[0]
        for family in families:
            members = own[own["family"] == family]
            if members.empty:
                continue
            block = pd.concat([base.assign(family=family), members], ignore_index=True)
            if kinematic_method == "angle_correlation":
                kin = block[kin_measure].to_numpy(dtype=float)
                kin = np.where(block["scenario"] == baseline_scenario, 1.0, kin)
            else:
                kin = ratio_score(block[kin_measure].to_numpy(dtype=float), float(base_row[kin_measure]))
            mom = ratio_score(
                block["peak_moment_nm"].to_numpy(dtype=float), float(base_row["peak_moment_nm"])
            )
            stab = stability_scores(
                block["oscillation_index"].to_numpy(dtype=float),
                baseline_oi=float(base_row["oscillation_index"]),
                method=stability_method,
            )
            for i, (_, r) in enumerate(block.iterrows()):
                rows.append(
                    {
                        "participant_id": participant,
                        "family": family,
                        "scenario": r["scenario"],
                        "kinematic_score": float(kin[i]),
                        "moment_score": float(mom[i]),
                        "stability_score": float(stab[i]),
                        "peak_moment_nm": float(r["peak_moment_nm"]),
                        "oscillation_index": float(r["oscillation_index"]),
                        "kinematic_measure": kin_measure,
                        "kinematic_value": float(r[kin_measure]),
                    }
                )
    return pd.DataFrame(rows)


def drop_scenarios(outcomes: pd.DataFrame, pairs: Mapping[tuple[str, str], str] | set) -> pd.DataFrame:
    """``outcomes`` without the rows of the given (participant, scenario) pairs (e.g. not applicable ones)."""
    if not pairs:
        return outcomes
    keys = pd.MultiIndex.from_frame(outcomes[["participant_id", "scenario"]])
    return outcomes[~keys.isin(list(pairs))].reset_index(drop=True)


def with_not_applicable(
    scores: pd.DataFrame,
    not_applicable: Mapping[tuple[str, str], str],
    *,
    families: Mapping[str, str | None],
) -> pd.DataFrame:
    """The scores table with a row per not-applicable (participant, scenario), scored NaN, and the columns
    ``applicable`` (bool) and ``not_applicable_reason`` (empty when applicable) on every row.

    Not-applicable rows follow the applicable rows of their participant and family, in scenario-name order,
    so equal inputs give identical tables.

    Args:
        scores: :func:`component_scores` (with ``mqi`` columns) of the applicable scenarios.
        not_applicable: (participant, scenario) -> reason.
        families: scenario -> its family.
    """
    out = scores.copy()
    out["applicable"] = True
    out["not_applicable_reason"] = ""
    if not not_applicable:
        return out
    extra = pd.DataFrame(
        [
            {
                "participant_id": p,
                "family": families[n],
                "scenario": n,
                "applicable": False,
                "not_applicable_reason": r,
            }
            for (p, n), r in sorted(not_applicable.items())
        ],
        columns=["participant_id", "family", "scenario", "applicable", "not_applicable_reason"],
    )
    combined = pd.concat([out, extra], ignore_index=True)
    family_rank = {f: i for i, f in enumerate(dict.fromkeys(combined["family"]))}
    combined["_family"] = combined["family"].map(family_rank)
    combined = combined.sort_values(["participant_id", "_family"], kind="stable").drop(columns="_family")
    return combined.reset_index(drop=True)[list(out.columns)]


def _check_weights(weights: Mapping[str, float]) -> dict[str, float]:
    """Validate MQI weights: exactly the three components, finite, >= 0, summing to 1 (within 1e-6)."""
    if set(weights) != set(COMPONENTS):
        raise ValueError(f"MQI weights must name exactly {COMPONENTS}, got {sorted(weights)}")
    w = {c: float(weights[c]) for c in COMPONENTS}
    if any(not np.isfinite(v) or v < 0 for v in w.values()):
        raise ValueError(f"MQI weights must be finite and >= 0, got {w}")
    total = sum(w.values())
    if abs(total - 1.0) > 1e-6:
        raise ValueError(f"MQI weights must sum to 1 (so that the MQI is on 0-100), got sum {total:.6g}")
    return w


def mqi(scores: pd.DataFrame, *, weights: Mapping[str, float]) -> pd.Series:
    """Movement Quality Index ``100 * sum_c w_c * score_c`` (§2.7).

    Args:
        scores: table with the :data:`SCORE_COLUMNS` (e.g. from :func:`component_scores`).
        weights: component -> weight (keys :data:`COMPONENTS`, >= 0, sum 1).

    Returns:
        The MQI per row (0-100 when every score is in [0, 1]), named ``"mqi"``, on ``scores``' index.

    Example:
        >>> s = pd.DataFrame({"kinematic_score": [0.77], "moment_score": [0.60], "stability_score": [0.126]})
        >>> round(float(mqi(s, weights=resolve_weights("equal")).iloc[0]), 2)  # published: 54.71
        49.87
    """
    w = _check_weights(weights)
    missing = [c for c in SCORE_COLUMNS if c not in scores.columns]
    if missing:
        raise ValueError(f"mqi: scores lack column(s) {missing}")
    total = sum(w[c] * scores[f"{c}_score"].astype(float) for c in COMPONENTS)
    return (100.0 * total).rename("mqi")


@dataclass(frozen=True)
class WeightFit:
    """Least-squares MQI weights from a table of published scores and MQIs.

    Attributes:
        weights: component -> weight.
        constrained: whether the weights were constrained to sum to 1.
        rmse_mqi: RMS residual of the fitted MQI (MQI points).
        max_abs_residual_mqi: largest absolute residual (MQI points).
        residuals_mqi: published minus fitted MQI per row (MQI points).
    """

    weights: dict[str, float]
    constrained: bool
    rmse_mqi: float
    max_abs_residual_mqi: float
    residuals_mqi: tuple[float, ...]


def fit_table4_weights(table4: pd.DataFrame, *, constrained: bool = True) -> WeightFit:
    """Estimate the MQI weights implied by Table 4 by (linear) least squares.

    Solves ``mqi / 100 ~ w_k K + w_m M + w_s S`` over all rows, without intercept; with ``constrained`` the
    weights are forced to sum to 1 (by eliminating ``w_s = 1 - w_k - w_m``).

    Args:
        table4: columns ``mqi, kinematic_score, moment_score, stability_score`` (the paper's Table 4).
        constrained: impose ``sum(w) = 1``.

    Returns:
        The :class:`WeightFit`.
    """
    cols = ["mqi", *SCORE_COLUMNS]
    missing = [c for c in cols if c not in table4.columns]
    if missing:
        raise ValueError(f"fit_table4_weights: table lacks column(s) {missing}")
    a = table4[list(SCORE_COLUMNS)].to_numpy(dtype=float)
    y = table4["mqi"].to_numpy(dtype=float) / 100.0
    if len(y) < 3:
        raise ValueError(f"fit_table4_weights: need at least 3 rows, got {len(y)}")
    if constrained:
        b = a[:, :2] - a[:, 2:3]
        z = y - a[:, 2]
        v, *_ = np.linalg.lstsq(b, z, rcond=None)
        w = np.array([v[0], v[1], 1.0 - v[0] - v[1]])
    else:
        w, *_ = np.linalg.lstsq(a, y, rcond=None)
    residuals = 100.0 * (y - a @ w)
    return WeightFit(
        weights={c: float(x) for c, x in zip(COMPONENTS, w, strict=True)},
        constrained=constrained,
        rmse_mqi=float(np.sqrt(np.mean(residuals**2))),
        max_abs_residual_mqi=float(np.max(np.abs(residuals))),
        residuals_mqi=tuple(float(r) for r in residuals),
    )


def resolve_weights(
    spec: str | Mapping[str, float], *, table4: pd.DataFrame | None = None
) -> dict[str, float]:
    """Turn a weight specification (config ``mqi.weights``) into component weights.

    Args:
        spec: ``"equal"`` (1/3 each, the paper's text §2.7), ``"table4"`` (constrained least-squares fit
            to the published Table 4, needs ``table4``) or an explicit mapping component -> weight.
        table4: the paper's Table 4 (for ``"table4"``).

    Returns:
        Validated weights.
    """
    if isinstance(spec, str):
        if spec == "equal":
            return dict.fromkeys(COMPONENTS, 1.0 / 3.0)
        if spec == "table4":
            if table4 is None:
                raise ValueError("MQI weights 'table4' need the paper's Table 4 (emgsim.reference)")
            return fit_table4_weights(table4, constrained=True).weights
        raise ValueError(f"MQI weights {spec!r} unknown; expected 'equal', 'table4' or a mapping")
    return _check_weights(spec)


def _ranks(values: np.ndarray) -> np.ndarray:
    """Ranks along the last axis, 1 = highest value; ties broken by position (stable, deterministic)."""
    order = np.argsort(-values, axis=-1, kind="stable")
    ranks = np.empty_like(order)
    np.put_along_axis(ranks, order, np.arange(1, values.shape[-1] + 1), axis=-1)
    return ranks


def weight_sensitivity(
    scores: pd.DataFrame,
    *,
    n_samples: int,
    seed: int,
    concentration: float = 1.0,
    reference_weights: Mapping[str, float] | None = None,
) -> pd.DataFrame:
    """MQI and within-family ranking under Dirichlet-sampled weights (the paper's future work, §2.7, §4).

    Weights ``w ~ Dirichlet(concentration * (1, 1, 1))`` (``concentration = 1``: uniform on the simplex).
    For each sample the MQI of every row is computed and the conditions of each participant x family are
    ranked (1 = best).

    Args:
        scores: output of :func:`component_scores`.
        n_samples: number of weight samples (>= 1).
        seed: seed of ``numpy.random.default_rng`` (same seed -> identical output).
        concentration: Dirichlet concentration (> 0); larger values keep weights nearer equal.
        reference_weights: weights of the reference ranking (default equal).

    Returns:
        One row per input row: ``participant_id, family, scenario``, ``mqi_reference``, ``rank_reference``,
        ``mqi_mean``, ``mqi_sd``, ``mqi_p05``, ``mqi_p95``, ``rank_mean``, ``p_rank_reference`` (share of
        samples with the reference rank), ``p_family_order_reference`` (share of samples in which the whole
        ordering of the participant x family equals the reference ordering) and ``kendall_tau_mean`` (mean
        Kendall tau of each sample's family ordering against the reference; 1 = identical).
    """
    if n_samples < 1:
        raise ValueError(f"weight_sensitivity: n_samples must be >= 1, got {n_samples}")
    if not concentration > 0:
        raise ValueError(f"weight_sensitivity: concentration must be > 0, got {concentration}")
    ref = _check_weights(reference_weights or dict.fromkeys(COMPONENTS, 1.0 / 3.0))
    rng = np.random.default_rng(seed)
    w = rng.dirichlet(np.full(len(COMPONENTS), float(concentration)), size=n_samples)  # (n, 3)
    s = scores[list(SCORE_COLUMNS)].to_numpy(dtype=float)  # (rows, 3)
    samples = 100.0 * w @ s.T  # (n, rows)
    ref_mqi = 100.0 * s @ np.array([ref[c] for c in COMPONENTS])
    out = scores[["participant_id", "family", "scenario"]].copy().reset_index(drop=True)
    out["mqi_reference"] = ref_mqi
    out["mqi_mean"] = samples.mean(axis=0)
    out["mqi_sd"] = samples.std(axis=0, ddof=1) if n_samples > 1 else 0.0
    out["mqi_p05"] = np.quantile(samples, 0.05, axis=0)
    out["mqi_p95"] = np.quantile(samples, 0.95, axis=0)
    for col in (
        "rank_reference",
        "rank_mean",
        "p_rank_reference",
        "p_family_order_reference",
        "kendall_tau_mean",
    ):
        out[col] = np.nan
    groups = out.groupby(["participant_id", "family"], sort=False).indices
    for idx in groups.values():
        idx = np.asarray(idx)
        ref_rank = _ranks(ref_mqi[idx])
        ranks = _ranks(samples[:, idx])  # (n, k)
        same = ranks == ref_rank
        k = len(idx)
        if k > 1:
            iu, ju = np.triu_indices(k, 1)
            ref_sign = np.sign(ref_rank[iu] - ref_rank[ju])
            tau = (np.sign(ranks[:, iu] - ranks[:, ju]) * ref_sign).mean(axis=1)
        else:
            tau = np.ones(n_samples)
        out.loc[idx, "rank_reference"] = ref_rank
        out.loc[idx, "rank_mean"] = ranks.mean(axis=0)
        out.loc[idx, "p_rank_reference"] = same.mean(axis=0)
        out.loc[idx, "p_family_order_reference"] = float(same.all(axis=1).mean())
        out.loc[idx, "kendall_tau_mean"] = float(tau.mean())
    return out


def ranking_stability(sensitivity: pd.DataFrame) -> pd.DataFrame:
    """One row per participant x family summarising :func:`weight_sensitivity`.

    Args:
        sensitivity: output of :func:`weight_sensitivity`.

    Returns:
        ``participant_id, family, n_conditions, reference_order`` (conditions best to worst under the
        reference weights, joined by ``" > "``), ``p_family_order_reference``, ``kendall_tau_mean``,
        ``least_stable_condition`` (lowest share of samples keeping its reference rank) and its
        ``p_rank_reference``.
    """
    rows = []
    for (participant, family), g in sensitivity.groupby(["participant_id", "family"], sort=False):
        ordered = g.sort_values("rank_reference", kind="stable")
        weakest = g.sort_values("p_rank_reference", kind="stable").iloc[0]
        rows.append(
            {
                "participant_id": participant,
                "family": family,
                "n_conditions": len(g),
                "reference_order": " > ".join(ordered["scenario"].astype(str)),
                "p_family_order_reference": float(g["p_family_order_reference"].iloc[0]),
                "kendall_tau_mean": float(g["kendall_tau_mean"].iloc[0]),
                "least_stable_condition": weakest["scenario"],
                "p_rank_reference": float(weakest["p_rank_reference"]),
            }
        )
    return pd.DataFrame(rows)
