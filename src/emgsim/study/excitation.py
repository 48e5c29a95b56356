"""Excitation mapping: normalised EMG envelopes -> muscle excitations (paper mode and calibrated mode).

The paper (§2.2-2.3) drives each muscle with its normalised linear envelope directly: u_m(t) = e_m(t). The
calibrated mode is the mapping EMG-driven models use (Lloyd & Besier 2003, J Biomech 36:765; CEINMS,
Pizzolato et al. 2015): a gain, an electromechanical delay and a shape non-linearity,

    u_m(t) = f_A(g_m * e_m(t - d)),    f_A(x) = (exp(A x) - 1) / (exp(A) - 1),   A in [-3, 0),

with f_0(x) = x (the linear limit). ``g = 1, A = 0, d = 0`` is the paper's mapping and returns the envelope
arrays unchanged (byte-identical). The mapping acts on the envelopes *after* the scenario operators, so a
scenario's "-20 % EMG" means what it means in the paper.

Pure functions only; no file I/O.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True)
class ExcitationMapping:
    """Per-muscle gains, one shape factor and one electromechanical delay.

    Attributes:
        gains: muscle -> gain g (-); a muscle not listed has gain 1.
        shape_a: Lloyd & Besier shape factor A (-), ``0`` for the linear map, else in [-3, 0).
        delay_s: electromechanical delay d (s) >= 0: the excitation lags the EMG by d.
    """

    gains: Mapping[str, float] = field(default_factory=dict)
    shape_a: float = 0.0
    delay_s: float = 0.0

    def __post_init__(self) -> None:
        if not (-3.0 <= self.shape_a <= 0.0):
            raise ValueError(f"ExcitationMapping.shape_a: expected a value in [-3, 0], got {self.shape_a}")
        if not (self.delay_s >= 0.0 and np.isfinite(self.delay_s)):
            raise ValueError(f"ExcitationMapping.delay_s: expected a finite value >= 0, got {self.delay_s}")
        for muscle, g in self.gains.items():
            if not (g > 0.0 and np.isfinite(g)):
                raise ValueError(f"ExcitationMapping.gains[{muscle!r}]: expected a finite value > 0, got {g}")

    def gain(self, muscle: str) -> float:
        """The gain of ``muscle`` (1 when not listed)."""
        return float(self.gains.get(muscle, 1.0))

    @property
    def is_identity(self) -> bool:
        """True for the paper's mapping (every gain 1, A = 0, d = 0)."""
        return self.shape_a == 0.0 and self.delay_s == 0.0 and all(g == 1.0 for g in self.gains.values())


#: The paper's mapping: the normalised envelope is the excitation (§2.2-2.3).
PAPER_MAPPING = ExcitationMapping()


def shape_nonlinearity(x: np.ndarray, shape_a: float) -> np.ndarray:
    """Lloyd & Besier's f_A(x) = (exp(A x) - 1) / (exp(A) - 1); ``x`` itself (same object) for A = 0."""
    if shape_a == 0.0:
        return x
    return np.expm1(shape_a * np.asarray(x, dtype=float)) / np.expm1(shape_a)


def inverse_shape_nonlinearity(u: np.ndarray, shape_a: float) -> np.ndarray:
    """The inverse of :func:`shape_nonlinearity`: x = log(1 + u (exp(A) - 1)) / A; ``u`` for A = 0."""
    if shape_a == 0.0:
        return u
    return np.log1p(np.asarray(u, dtype=float) * np.expm1(shape_a)) / shape_a


def delayed(time_s: np.ndarray, values: np.ndarray, delay_s: float) -> np.ndarray:
    """``values(t - delay_s)`` on ``time_s``, linearly interpolated, holding the first value before the start.

    ``values`` itself (same object) for a zero delay.
    """
    if delay_s == 0.0:
        return values
    t = np.asarray(time_s, dtype=float)
    return np.interp(t - delay_s, t, np.asarray(values, dtype=float))


def apply_mapping(
    time_s: np.ndarray, envelopes: Mapping[str, np.ndarray], mapping: ExcitationMapping
) -> dict[str, np.ndarray]:
    """Excitations u_m(t) = f_A(g_m e_m(t - d)) of every muscle in ``envelopes``.

    With :data:`PAPER_MAPPING` the returned arrays are the input arrays (byte-identical). Raises
    ``ValueError`` when a mapped excitation leaves [0, 1] (a gain above 1 on an envelope peaking at 1).
    """
    out: dict[str, np.ndarray] = {}
    for muscle, e in envelopes.items():
        g = mapping.gain(muscle)
        x = delayed(time_s, e, mapping.delay_s)
        x = x if g == 1.0 else g * np.asarray(x, dtype=float)
        u = shape_nonlinearity(x, mapping.shape_a)
        if u.size and (np.min(u) < 0.0 or np.max(u) > 1.0):
            raise ValueError(
                f"excitation of {muscle}: mapped values span [{np.min(u):.4g}, {np.max(u):.4g}], "
                "expected [0, 1] (gain x envelope above 1?)"
            )
        out[muscle] = u
    return out


def drive_from_excitation(u: np.ndarray, *, gain: float, shape_a: float) -> np.ndarray:
    """The mapping's inverse without the delay: g e = f_A^-1(u), so e = f_A^-1(u) / g."""
    return np.asarray(inverse_shape_nonlinearity(u, shape_a), dtype=float) / gain
