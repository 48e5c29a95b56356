"""Dynamic consistency (calibration-free), the measurement behind the screening criterion ``moment_corr``:
can the EMG explain the recorded motion?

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

This module measures the per-cycle correlations (:func:`cycle_correlations`); the screening criterion, its
threshold ``screening.consistency.min_moment_correlation`` (config schema, default 0.5) and the pass/fail
rule (the median over a participant's cycles, ``direction: min``) are
:func:`emgsim.study.screening.check_dynamic_consistency`, computed by the ``screening`` rule. Measured
(docs/notes/screening.md, tests/test_screening_consistency.py, benchmarks/calibration.py):

* dynamically consistent constructed data (:mod:`emgsim.synth.consistent`: the engine's own
  simulations, A from -0.5 to -2.5, delays 15-80 ms, triceps co-contraction x0.6 to x3 of the design,
  1-3 % envelope noise): every cycle r = 0.92-0.96; the digital twin (``emgsim twin``): participant
  medians 0.94-0.96;
* the committed synthetic cohort (EMG drive and angle drawn independently): per-participant medians -0.21 to
  -0.05, no cycle above 0.08 (P01..P05, 101 cycles); independently drawn envelopes and angle
  (:func:`emgsim.synth.consistent.make_independent_data`): -0.32 to 0.24.

0.5 lies between with a margin of >= 0.26 to either side. Real recordings (crosstalk, other strengths than
the model's) will sit below the constructed data's 0.92; the margin is for that.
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
    Cycle,
    NoAngleError,
    cycles_from_activations,
    moments_along_angle,
    simulation_envelopes,
    spec_from_config,
)
from emgsim.study.screening import MOMENT_CORRELATION_COLUMNS

#: The :class:`~emgsim.study.calibration.NoAngleError` message :func:`cycle_correlations` raises for a
#: participant without an angle (the screening row's note).
NO_ANGLE_NOTE = "no elbow angle recorded: the dynamic-consistency criterion needs one"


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


def cycle_correlations(
    model: ElbowModel,
    activations: pd.DataFrame,
    *,
    absent_muscles: Sequence[str] = (),
    spec: CalibrationSpec | None = None,
    label: str = "consistency",
) -> pd.DataFrame:
    """Per-cycle ``moment_corr`` of a participant's ``activations.parquet`` table (paper mapping, in table
    order): the input of :func:`emgsim.study.screening.check_dynamic_consistency`.

    Args:
        model: the elbow model.
        activations: the participant's ``activations.parquet`` table (with ``angle_deg``).
        absent_muscles: muscles without EMG (driven by ``spec.unrecorded``; default zero, paper §2.3).
        spec: the unrecorded-muscle rule and angle low-pass used (default: the schema defaults of
            ``excitation_mapping``, i.e. unrecorded muscles zero and a 6 Hz angle low-pass); the gains are
            always the paper mapping's (unit).
        label: names the data in error messages.

    Returns:
        Columns :data:`~emgsim.study.screening.MOMENT_CORRELATION_COLUMNS`, one row per cycle.

    Raises:
        NoAngleError: no angle was recorded (message :data:`NO_ANGLE_NOTE`): the criterion is not
            applicable.
        CalibrationError: a malformed table (names ``label``).
    """
    if "angle_deg" not in activations.columns:
        raise NoAngleError(NO_ANGLE_NOTE)
    muscles = tuple(model.muscles)
    cycles = cycles_from_activations(activations, muscles=muscles, source=label)
    moments = cycle_moments(model, cycles, spec=spec, absent_muscles=absent_muscles, label=label)
    return pd.DataFrame(
        [(m.trial, m.cycle, m.correlation) for m in moments], columns=list(MOMENT_CORRELATION_COLUMNS)
    )
