"""Dynamic-consistency screening criterion (calibration-free): can the EMG explain the recorded motion?

An EMG-driven simulation can only reproduce a recorded movement if the recorded EMG and the recorded angle
come from the same movement: the moment the muscles would produce from the EMG must rise and fall with the
moment the motion requires. Per cycle, along the recorded (low-passed) angle:

* required moment ``M_req(t) = I q'' + G(q) - M_passive,joint(q, q')`` (inverse dynamics of the model,
  :func:`emgsim.study.calibration.moments_along_angle`);
* EMG moment ``M_emg(t) = sum_m [a_m(t) U_m(t)] + M_passive,muscles(t)``: the paper's mapping (normalised
  envelope = excitation, unit gains, A = 0, d = 0), the engine's activation dynamics ``a_m``, a rigid-tendon
  muscle at the recorded kinematics (``U_m`` = moment per unit activation);

and the criterion value is their Pearson correlation ``moment_corr`` (-). It is scale-free, so it needs no
calibration and is unaffected by the paper mapping's ~20-fold excess of flexor strength; it is not invariant
to the flexor/extensor balance (unit gains weigh the normalised triceps envelope like the flexors'), which
is why the threshold leaves room below the consistent data's values.

Threshold (``excitation_mapping.consistency.min_moment_correlation``, default 0.5) and its rationale,
measured with benchmarks/calibration.py and tests/test_consistency.py:

* dynamically consistent constructed data (:mod:`emgsim.synth.consistent`: the engine's own
  simulations, A from -0.5 to -2.5, delays 15-80 ms, triceps co-contraction x0.6 to x3 of the design,
  1-3 % envelope noise): every cycle r = 0.92-0.96;
* the committed synthetic cohort (EMG drive and angle drawn independently): per-participant medians -0.21 to
  -0.05, no cycle above 0.08 (P01..P05, 101 cycles); independently drawn envelopes and angle
  (:func:`emgsim.synth.consistent.make_independent_data`): -0.32 to 0.24.

0.5 lies between with a margin of >= 0.26 to either side; a cycle below it is flagged, and a participant
fails when the median over its cycles is below it (``direction: min``). Real recordings (crosstalk, other
strengths than the model's) will sit below the constructed data's 0.92; the margin is for that.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import pandas as pd

from emgsim.biomech.model import ElbowModel
from emgsim.study.calibration import (
    ActivationModel,
    CalibrationSpec,
    spec_from_config,
    Cycle,
    NoAngleError,
    moments_along_angle,
    simulation_envelopes,
)
from emgsim.study.screening import TABLE_COLUMNS

#: Criterion name, family, unit and direction (screening style: ``direction: min`` passes at >= threshold).
CRITERION = "moment_corr"
FAMILY = "dynamic_consistency"
UNIT = "-"
DIRECTION = "min"
#: Default threshold (see the module docstring for its rationale).
DEFAULT_MIN_MOMENT_CORRELATION = 0.5

#: Columns of :func:`consistency_table`: the screening table's, with ``cycle`` in place of ``muscle``.
COLUMNS: tuple[str, ...] = tuple("cycle" if c == "muscle" else c for c in TABLE_COLUMNS)


@dataclass(frozen=True)
class CycleMoments:
    """Required and EMG moments of one cycle along its recorded angle (N m)."""

    trial: str
    cycle: int
    time_s: np.ndarray
    required_moment_nm: np.ndarray
    emg_moment_nm: np.ndarray

    @property
    def correlation(self) -> float:
        """Pearson r of the two moments (NaN when either is constant)."""
        a, b = self.required_moment_nm, self.emg_moment_nm
        if np.std(a) == 0 or np.std(b) == 0:
            return math.nan
        return float(np.corrcoef(a, b)[0, 1])


def cycle_moments(
    model: ElbowModel,
    cycles: Sequence[Cycle],
    *,
    spec: CalibrationSpec | None = None,
    absent_muscles: Sequence[str] = (),
    label: str = "consistency",
) -> list[CycleMoments]:
    """:class:`CycleMoments` of every cycle (paper mapping; unrecorded muscles by ``spec.unrecorded``).

    Raises:
        NoAngleError: a cycle has no recorded angle (the criterion is then not applicable).
    """
    spec = spec or spec_from_config({}, muscles=model.muscles)
    out = []
    activation: ActivationModel | None = None
    for c in cycles:
        if c.angle_deg is None:
            raise NoAngleError(
                f"{label}: trial {c.trial!r} cycle {c.cycle} has no recorded angle: the dynamic-consistency "
                "criterion needs one"
            )
        if activation is None:
            activation = ActivationModel(model, float(c.time_s[1] - c.time_s[0]))
        env = simulation_envelopes(c, spec=spec, absent_muscles=absent_muscles)
        mom = moments_along_angle(model, c.time_s, c.angle_deg, lowpass_hz=spec.angle_lowpass_hz)
        act = activation(c.time_s, env)
        emg = mom.active_moment_nm(act) + mom.passive_muscle_moment_nm
        out.append(CycleMoments(c.trial, c.cycle, c.time_s, mom.required_moment_nm, emg))
    return out


def margin(value: float, threshold: float) -> float:
    """Signed distance to the threshold in units of its headroom ``1 - threshold`` (> 0 passes), as
    :func:`emgsim.study.screening.margin` scales correlation criteria."""
    if not math.isfinite(value):
        return math.nan
    scale = 1.0 - threshold if threshold < 1.0 else 1.0
    return (value - threshold) / scale


def consistency_table(
    moments: Sequence[CycleMoments],
    *,
    participant_id: str,
    min_correlation: float = DEFAULT_MIN_MOMENT_CORRELATION,
) -> pd.DataFrame:
    """Screening-style rows: one per cycle, then one participant row (``trial = "*"``, ``cycle = -1``) with
    the median over cycles, which decides the participant's status."""
    rows = []

    def row(trial: str, cycle: int, value: float, note: str) -> dict:
        m = margin(value, min_correlation)
        status = "pass" if (math.isfinite(m) and m >= 0) else "fail"
        if not math.isfinite(value):
            note = note or "constant moment: correlation undefined (counted as a failure)"
        return {
            "participant_id": participant_id,
            "trial": trial,
            "cycle": cycle,
            "family": FAMILY,
            "criterion": CRITERION,
            "value": value,
            "unit": UNIT,
            "threshold": min_correlation,
            "direction": DIRECTION,
            "margin": m,
            "status": status,
            "note": note,
        }

    values = []
    for cm in moments:
        r = cm.correlation
        values.append(r)
        rows.append(row(cm.trial, cm.cycle, r, ""))
    finite = [v for v in values if math.isfinite(v)]
    median = float(np.median(finite)) if finite else math.nan
    rows.append(row("*", -1, median, f"median over {len(finite)} of {len(values)} cycles"))
    return pd.DataFrame(rows, columns=list(COLUMNS))


def participant_consistency(table: pd.DataFrame) -> tuple[float, str]:
    """(median r, status) of the participant row of :func:`consistency_table`."""
    row = table[table["trial"] == "*"].iloc[0]
    return float(row["value"]), str(row["status"])
