"""Declarative virtual-impairment scenarios (paper §2.4).

A scenario is a named, ordered list of *operators* applied to one movement cycle of the baseline (healthy)
normalised activations; a *family* groups the levels of one impairment mechanism and the baseline belongs to
every family. Scenarios are declared in ``config/scenarios.yaml`` and validated against
the bundled ``scenarios`` schema (``src/emgsim/schemas/scenarios.schema.yaml``) plus the semantic checks a
schema cannot express.

Operators (registry :data:`OPERATORS`):

``scale`` (§2.4.1 weakness, §2.4.2 co-activation)
    ``a_out = factor * a``.
``spasticity`` (§2.4.3)
    ``a_out = T + (1 - T) * G * (mean(a) + D * (a - mean(a)))`` with tonic level ``T``, phasic gain ``G`` and
    modulation depth ``D``; ``mean`` is the cycle mean of the muscle's baseline activation.
``tremor`` (§2.4.4)
    ``a_out = a * (1 + A * w(phase) * sin(2 pi f t + phi_m))`` with a raised-cosine episode window ``w``.

Operators compose in order; the excitations are clipped to [0, 1] once, after the last operator, and the
clipped fraction per muscle is returned in the metadata. Muscles without EMG (``absent_muscles``) are never
driven by an operator (paper §2.1: they contribute only passively); skipped muscles are recorded.

Value bounds live in the schema only; the operator dataclasses check just what their own arithmetic needs
(finite values, a positive frequency, consistent windows), so programmatic use stays possible for tests and
sensitivity studies.

Adding an operator is one frozen dataclass (``op`` class variable, ``muscles``, ``from_config``,
``to_config``), one apply function, one :func:`register_operator` call and one schema entry.

Example:
    >>> import numpy as np, pandas as pd
    >>> cycle = pd.DataFrame({"time_s": [0.0, 0.5, 1.0], "phase_pct": [0.0, 50.0, 100.0],
    ...                       "BIClong": [0.1, 0.5, 0.2], "TRIlong": [0.2, 0.1, 0.3],
    ...                       "BRA": [0.0, 0.4, 0.1], "BRD": [0.1, 0.3, 0.1]})
    >>> weak = Scenario(name="w", family="weakness", level_label="-50 %",
    ...                 operators=(Scale(muscles=("BIClong",), factor=0.5),))
    >>> excitations, meta = apply_scenario(cycle, weak)
    >>> excitations["BIClong"].tolist(), meta["clipped_fraction"]["BIClong"]
    ([0.05, 0.25, 0.1], {'below_0': 0.0, 'above_1': 0.0})
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType
from typing import Any, ClassVar, Protocol, Self

import jsonschema
import numpy as np
import pandas as pd

from emgsim import MUSCLES
from emgsim.errors import ConfigError
from emgsim.resources import schema_path
from emgsim.yamlio import read_yaml

__all__ = [
    "OPERATORS",
    "ApplyResult",
    "DEFAULT_SCHEMA_PATH",
    "CycleGrid",
    "OperatorParameterError",
    "OperatorSpec",
    "Scale",
    "Scenario",
    "ScenarioError",
    "ScenarioSet",
    "Spasticity",
    "Tremor",
    "apply_scale",
    "apply_scenario",
    "apply_spasticity",
    "apply_tremor",
    "episode_window",
    "load_scenarios",
    "merge_windows",
    "register_operator",
]

#: Schema of ``config/scenarios.yaml`` (package data ``emgsim/schemas/scenarios.schema.yaml``).
DEFAULT_SCHEMA_PATH: Path = schema_path("scenarios")

#: A tremor needs at least this many samples per period on the activation grid to be represented without
#: gross distortion (Nyquist would be 2; with 4 the largest sample is >= cos(45 deg) = 71 % of the peak).
MIN_SAMPLES_PER_TREMOR_PERIOD: float = 4.0

#: Relative tolerance on the spacing of ``time_s`` for the grid to count as uniform (resampled grid, §2.2).
_UNIFORM_GRID_RTOL: float = 1e-6


class ScenarioError(ConfigError):
    """A scenario file or scenario is invalid; ``str(err)`` names the file, the scenario and the field."""


class OperatorParameterError(ConfigError):
    """An operator parameter is invalid in a way the schema cannot express.

    Attributes:
        field: name of the offending parameter (e.g. ``"windows_pct"``), used to locate the error in a file.
    """

    def __init__(self, field_name: str, message: str) -> None:
        super().__init__(f"{field_name}: {message}")
        self.field = field_name
        self.message = message


# --------------------------------------------------------------------------------------------------------
# Operators
# --------------------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class CycleGrid:
    """The time base of one movement cycle, handed to every operator.

    Attributes:
        time_s: sample times from the cycle onset (s), uniform and strictly increasing.
        phase_pct: movement-cycle phase of each sample (%, 0-100, non-decreasing).
        dt_s: the grid step (s).
    """

    time_s: np.ndarray
    phase_pct: np.ndarray
    dt_s: float


class OperatorParams(Protocol):
    """What every operator dataclass provides (see :func:`register_operator`)."""

    op: ClassVar[str]

    @property
    def muscles(self) -> tuple[str, ...]: ...

    @classmethod
    def from_config(cls, params: Mapping[str, Any]) -> Self: ...

    def to_config(self) -> dict[str, Any]: ...


def _distinct_muscles(muscles: Sequence[str], *, field_name: str = "muscles") -> tuple[str, ...]:
    """Return ``muscles`` as a tuple, raising :class:`OperatorParameterError` if empty or repeated."""
    out = tuple(str(m) for m in muscles)
    if not out:
        raise OperatorParameterError(field_name, "at least one muscle is required")
    repeated = sorted({m for m in out if out.count(m) > 1})
    if repeated:
        raise OperatorParameterError(field_name, f"muscles listed more than once: {repeated}")
    return out


@dataclass(frozen=True)
class Scale:
    """Multiply the listed muscles' activations by ``factor`` (paper §2.4.1 weakness, §2.4.2 co-activation).

    Attributes:
        muscles: muscles to scale.
        factor: dimensionless multiplier (0.8 = -20 %, 1.2 = +20 %).
    """

    op: ClassVar[str] = "scale"
    muscles: tuple[str, ...]
    factor: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "muscles", _distinct_muscles(self.muscles))
        if not math.isfinite(self.factor):
            raise OperatorParameterError("factor", f"must be finite, got {self.factor!r}")

    @classmethod
    def from_config(cls, params: Mapping[str, Any]) -> Self:
        """Build from a schema-validated config mapping (``op`` excluded)."""
        return cls(muscles=tuple(params["muscles"]), factor=float(params["factor"]))

    def to_config(self) -> dict[str, Any]:
        """Plain-dict form (JSON/YAML-ready), ``op`` included."""
        return {"op": self.op, "muscles": list(self.muscles), "factor": self.factor}


@dataclass(frozen=True)
class Spasticity:
    """Spasticity-like activation (paper §2.4.3): tonic level, enhanced phasic drive, reduced modulation.

    ``a_out = tonic_level + (1 - tonic_level) * phasic_gain * (mean(a) + modulation_depth * (a - mean(a)))``

    Attributes:
        muscles: muscles made spastic.
        tonic_level: basal activation added throughout the cycle (normalised activation units, [0, 1)).
        phasic_gain: gain (>= 1, dimensionless) on the movement-related drive.
        modulation_depth: fraction [0, 1] of the baseline's deviation from its cycle mean that is kept.
    """

    op: ClassVar[str] = "spasticity"
    muscles: tuple[str, ...]
    tonic_level: float
    phasic_gain: float
    modulation_depth: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "muscles", _distinct_muscles(self.muscles))
        for name in ("tonic_level", "phasic_gain", "modulation_depth"):
            if not math.isfinite(getattr(self, name)):
                raise OperatorParameterError(name, f"must be finite, got {getattr(self, name)!r}")

    @classmethod
    def from_config(cls, params: Mapping[str, Any]) -> Self:
        """Build from a schema-validated config mapping (``op`` excluded)."""
        return cls(
            muscles=tuple(params["muscles"]),
            tonic_level=float(params["tonic_level"]),
            phasic_gain=float(params["phasic_gain"]),
            modulation_depth=float(params["modulation_depth"]),
        )

    def to_config(self) -> dict[str, Any]:
        """Plain-dict form (JSON/YAML-ready), ``op`` included."""
        return {
            "op": self.op,
            "muscles": list(self.muscles),
            "tonic_level": self.tonic_level,
            "phasic_gain": self.phasic_gain,
            "modulation_depth": self.modulation_depth,
        }


def merge_windows(windows_pct: Sequence[Sequence[float]]) -> tuple[tuple[float, float], ...]:
    """Sort episodes and merge those that touch or overlap.

    Args:
        windows_pct: episodes as ``(start, end)`` in % of the movement cycle, ``start < end``.

    Returns:
        Disjoint episodes in increasing order; e.g. ``((20, 60), (60, 85))`` -> ``((20.0, 85.0),)``.

    Raises:
        OperatorParameterError: an episode is not a pair with ``0 <= start < end <= 100``.
    """
    episodes: list[tuple[float, float]] = []
    for i, window in enumerate(windows_pct):
        if len(window) != 2:
            raise OperatorParameterError(
                "windows_pct", f"episode {i} must be [start, end], got {list(window)}"
            )
        start, end = float(window[0]), float(window[1])
        if not (0.0 <= start < end <= 100.0):
            raise OperatorParameterError(
                "windows_pct", f"episode {i} [{start}, {end}] must satisfy 0 <= start < end <= 100"
            )
        episodes.append((start, end))
    if not episodes:
        raise OperatorParameterError("windows_pct", "at least one episode is required")
    merged: list[tuple[float, float]] = []
    for start, end in sorted(episodes):
        if merged and start <= merged[-1][1]:
            merged[-1] = (merged[-1][0], max(merged[-1][1], end))
        else:
            merged.append((start, end))
    return tuple(merged)


def episode_window(
    phase_pct: np.ndarray, *, windows_pct: Sequence[Sequence[float]], edge_width_pct: float
) -> np.ndarray:
    """Raised-cosine (Tukey) window over the tremor episodes.

    Touching or overlapping episodes are merged first (:func:`merge_windows`). Inside each merged episode
    ``[s, e]`` the window rises as ``0.5 * (1 - cos(pi * x / W))`` over ``x = phase - s`` in ``[0, W]``, is 1
    in the middle and falls symmetrically before ``e``; it is exactly 0 at and outside the episode bounds.

    Args:
        phase_pct: movement-cycle phase (%) of each sample.
        windows_pct: episodes ``(start, end)`` in % of the cycle.
        edge_width_pct: ramp width ``W`` (% of the cycle), ``0 < W <= (e - s) / 2`` for every merged episode.

    Returns:
        Window values in [0, 1], same shape as ``phase_pct``.

    Raises:
        OperatorParameterError: invalid episodes or an edge wider than half a merged episode.
    """
    merged = merge_windows(windows_pct)
    _check_edge_width(merged, edge_width_pct)
    phase = np.asarray(phase_pct, dtype=np.float64)
    window = np.zeros_like(phase)
    for start, end in merged:
        inside = (phase > start) & (phase < end)
        distance = np.minimum(np.minimum(phase - start, end - phase), edge_width_pct)
        window = np.where(inside, 0.5 * (1.0 - np.cos(np.pi * distance / edge_width_pct)), window)
    return window


def _check_edge_width(merged: tuple[tuple[float, float], ...], edge_width_pct: float) -> None:
    """Raise unless ``0 < edge_width_pct <= half of the shortest merged episode``."""
    shortest = min(end - start for start, end in merged)
    if not (0.0 < edge_width_pct <= shortest / 2.0):
        raise OperatorParameterError(
            "edge_width_pct",
            f"must be > 0 and at most half the shortest merged episode ({shortest / 2.0:g} %), "
            f"got {edge_width_pct:g}",
        )


@dataclass(frozen=True)
class Tremor:
    """Episodic multiplicative tremor oscillation (paper §2.4.4).

    ``a_out = a * (1 + amplitude * w(phase) * sin(2 pi frequency_hz t + phase_deg[m]))``

    Attributes:
        phase_deg: ``(muscle, phase)`` pairs: the muscles the tremor acts on and each one's oscillation phase
            (deg) relative to the cycle onset (antagonist 180 deg from the agonists).
        amplitude: modulation amplitude relative to the baseline activation (0.2 = 20 %), in [0, 1].
        frequency_hz: tremor frequency (Hz).
        windows_pct: tremor episodes ``(start, end)`` in % of the movement cycle (merged if touching).
        edge_width_pct: raised-cosine ramp width (% of the cycle) inside each merged episode.
    """

    op: ClassVar[str] = "tremor"
    phase_deg: tuple[tuple[str, float], ...]
    amplitude: float
    frequency_hz: float
    windows_pct: tuple[tuple[float, float], ...]
    edge_width_pct: float

    def __post_init__(self) -> None:
        pairs = tuple((str(m), float(p)) for m, p in self.phase_deg)
        _distinct_muscles([m for m, _ in pairs], field_name="phase_deg")
        object.__setattr__(self, "phase_deg", pairs)
        object.__setattr__(self, "windows_pct", tuple((float(s), float(e)) for s, e in self.windows_pct))
        if not math.isfinite(self.amplitude):
            raise OperatorParameterError("amplitude", f"must be finite, got {self.amplitude!r}")
        if not (math.isfinite(self.frequency_hz) and self.frequency_hz > 0.0):
            raise OperatorParameterError("frequency_hz", f"must be finite and > 0, got {self.frequency_hz!r}")
        _check_edge_width(merge_windows(self.windows_pct), self.edge_width_pct)

    @property
    def muscles(self) -> tuple[str, ...]:
        """The muscles the tremor acts on, in declaration order."""
        return tuple(m for m, _ in self.phase_deg)

    @classmethod
    def from_config(cls, params: Mapping[str, Any]) -> Self:
        """Build from a schema-validated config mapping (``op`` excluded)."""
        return cls(
            phase_deg=tuple((str(m), float(p)) for m, p in params["phase_deg"].items()),
            amplitude=float(params["amplitude"]),
            frequency_hz=float(params["frequency_hz"]),
            windows_pct=tuple((float(s), float(e)) for s, e in params["windows_pct"]),
            edge_width_pct=float(params["edge_width_pct"]),
        )

    def to_config(self) -> dict[str, Any]:
        """Plain-dict form (JSON/YAML-ready), ``op`` included."""
        return {
            "op": self.op,
            "phase_deg": dict(self.phase_deg),
            "amplitude": self.amplitude,
            "frequency_hz": self.frequency_hz,
            "windows_pct": [list(w) for w in self.windows_pct],
            "edge_width_pct": self.edge_width_pct,
        }


#: What an apply function returns: the new arrays of the muscles it changed, and derived parameters
#: (plain JSON-ready values) recorded in the scenario metadata.
ApplyResult = tuple[dict[str, np.ndarray], dict[str, Any]]


def apply_scale(signals: Mapping[str, np.ndarray], op: Scale, *, grid: CycleGrid) -> ApplyResult:
    """``a_out = factor * a`` for ``op.muscles``.

    Args:
        signals: current activation per muscle (normalised), arrays on ``grid``.
        op: the operator.
        grid: the cycle's time base (unused; part of the operator interface).

    Returns:
        The scaled arrays and no derived parameters.
    """
    del grid
    return {m: op.factor * signals[m] for m in op.muscles}, {}


def apply_spasticity(signals: Mapping[str, np.ndarray], op: Spasticity, *, grid: CycleGrid) -> ApplyResult:
    """``a_out = T + (1 - T) * G * (mean(a) + D * (a - mean(a)))`` for ``op.muscles``.

    ``mean(a)`` is the mean of the muscle's current activation over the cycle (uniform grid, so the sample
    mean is the time average). The minimum rises with ``T`` and with falling ``D``; the modulation depth
    ``max - min`` becomes ``(1 - T) * G * D`` times the input's.

    Args:
        signals: current activation per muscle (normalised), arrays on ``grid``.
        op: the operator.
        grid: the cycle's time base (unused; part of the operator interface).

    Returns:
        The new arrays and, as derived parameters, the cycle mean used per muscle (``cycle_mean``).
    """
    del grid
    out: dict[str, np.ndarray] = {}
    means: dict[str, float] = {}
    for m in op.muscles:
        a = signals[m]
        mean = float(np.mean(a))
        means[m] = mean
        out[m] = op.tonic_level + (1.0 - op.tonic_level) * op.phasic_gain * (
            mean + op.modulation_depth * (a - mean)
        )
    return out, {"cycle_mean": means}


def apply_tremor(signals: Mapping[str, np.ndarray], op: Tremor, *, grid: CycleGrid) -> ApplyResult:
    """``a_out = a * (1 + A * w(phase) * sin(2 pi f t + phi_m))`` for the tremor's muscles.

    Args:
        signals: current activation per muscle (normalised), arrays on ``grid``.
        op: the operator.
        grid: the cycle's time base: ``time_s`` drives the oscillation, ``phase_pct`` the episode window.

    Returns:
        The new arrays and, as derived parameters, the merged episodes (``merged_windows_pct``) and the
        number of samples per tremor period (``samples_per_period``).

    Raises:
        ValueError: the grid has fewer than :data:`MIN_SAMPLES_PER_TREMOR_PERIOD` samples per period.
    """
    samples_per_period = 1.0 / (op.frequency_hz * grid.dt_s)
    if samples_per_period < MIN_SAMPLES_PER_TREMOR_PERIOD:
        raise ValueError(
            f"tremor at {op.frequency_hz:g} Hz needs a grid step of at most "
            f"{1.0 / (MIN_SAMPLES_PER_TREMOR_PERIOD * op.frequency_hz):g} s; the activations have "
            f"dt_s = {grid.dt_s:g} s ({samples_per_period:.2f} samples per period)"
        )
    window = episode_window(grid.phase_pct, windows_pct=op.windows_pct, edge_width_pct=op.edge_width_pct)
    omega_t = 2.0 * np.pi * op.frequency_hz * grid.time_s
    out = {
        m: signals[m] * (1.0 + op.amplitude * window * np.sin(omega_t + np.deg2rad(phase)))
        for m, phase in op.phase_deg
    }
    derived = {
        "merged_windows_pct": [list(w) for w in merge_windows(op.windows_pct)],
        "samples_per_period": samples_per_period,
    }
    return out, derived


@dataclass(frozen=True)
class OperatorSpec:
    """A registered operator: its parameter dataclass and its apply function."""

    params_type: type[OperatorParams]
    apply: Callable[..., ApplyResult]


#: Operator registry: name (the ``op`` key in the config) -> :class:`OperatorSpec`.
OPERATORS: dict[str, OperatorSpec] = {}


def register_operator(params_type: type[OperatorParams], apply: Callable[..., ApplyResult]) -> None:
    """Register an operator under ``params_type.op``.

    Args:
        params_type: frozen dataclass with class variable ``op``, a ``muscles`` tuple, ``from_config`` and
            ``to_config``.
        apply: ``apply(signals, op, *, grid) -> (changed arrays, derived parameters)``, pure.

    Raises:
        ValueError: the name is already registered.
    """
    name = params_type.op
    if name in OPERATORS:
        raise ValueError(f"operator {name!r} is already registered")
    OPERATORS[name] = OperatorSpec(params_type=params_type, apply=apply)


register_operator(Scale, apply_scale)
register_operator(Spasticity, apply_spasticity)
register_operator(Tremor, apply_tremor)


# --------------------------------------------------------------------------------------------------------
# Scenarios
# --------------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class Scenario:
    """One virtual condition: an ordered list of operators on the baseline activations.

    Attributes:
        name: distinct name, used as a file name.
        family: the family it belongs to; ``None`` for the baseline, which belongs to every family.
        level_label: human-readable level (e.g. ``"-20 %"``, ``"mild"``).
        operators: operator dataclasses, applied in order (empty for the baseline).
        paper_condition: its condition name in the paper's Table 4, if the paper has it.
        description: free text.
    """

    name: str
    family: str | None
    level_label: str
    operators: tuple[OperatorParams, ...]
    paper_condition: str | None = None
    description: str = ""

    @property
    def is_baseline(self) -> bool:
        """True for the baseline (no family, no operator)."""
        return self.family is None


@dataclass(frozen=True)
class ScenarioSet:
    """All scenarios of a scenario file.

    Attributes:
        scenarios: distinct scenarios in file order, the baseline first.
        families: family -> scenario names in order, the baseline first.
        source: the file they were loaded from.
        muscles: the model muscles they were validated against.
    """

    scenarios: tuple[Scenario, ...]
    families: Mapping[str, tuple[str, ...]]
    source: Path
    muscles: tuple[str, ...]
    _by_name: Mapping[str, Scenario] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "_by_name", MappingProxyType({s.name: s for s in self.scenarios}))

    @property
    def baseline(self) -> Scenario:
        """The baseline scenario."""
        return self.scenarios[0]

    @property
    def names(self) -> tuple[str, ...]:
        """Scenario names in order, the baseline first."""
        return tuple(s.name for s in self.scenarios)

    def family(self, family: str) -> tuple[Scenario, ...]:
        """The scenarios of ``family`` in order, the baseline first."""
        if family not in self.families:
            raise KeyError(f"{self.source}: no family {family!r}; families: {list(self.families)}")
        return tuple(self._by_name[n] for n in self.families[family])

    def __getitem__(self, name: str) -> Scenario:
        try:
            return self._by_name[name]
        except KeyError:
            raise KeyError(f"{self.source}: no scenario {name!r}; scenarios: {list(self._by_name)}") from None

    def __contains__(self, name: object) -> bool:
        return name in self._by_name

    def __iter__(self) -> Iterator[Scenario]:
        return iter(self.scenarios)

    def __len__(self) -> int:
        return len(self.scenarios)


def _read_yaml(path: Path, *, what: str) -> Any:
    """Parse a YAML file, turning I/O and syntax errors into :class:`ScenarioError` naming the file."""
    return read_yaml(path, what=what, error=ScenarioError, templates=True)


def _format_path(parts: Sequence[Any]) -> str:
    """``['operators', 0, 'factor']`` -> ``'operators[0].factor'``."""
    out = ""
    for part in parts:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out


def _locate(data: Any, path: Sequence[Any]) -> tuple[str, str]:
    """Name the scenario (or family / top level) and the field that a path into the config points at."""
    parts = list(path)
    if parts[:1] == ["baseline"]:
        name = data["baseline"].get("name") if isinstance(data.get("baseline"), dict) else None
        return f"scenario '{name or 'baseline'}'", _format_path(parts[1:])
    if parts[:1] == ["families"] and len(parts) >= 2:
        family = parts[1]
        if len(parts) >= 4 and parts[2] == "levels" and isinstance(parts[3], int):
            try:
                name = data["families"][family]["levels"][parts[3]].get("name")
            except (AttributeError, KeyError, IndexError, TypeError):
                name = None
            label = f"'{name}'" if isinstance(name, str) else f"#{parts[3] + 1} of family '{family}'"
            return f"scenario {label}", _format_path(parts[4:])
        return f"family '{family}'", _format_path(parts[2:])
    return "top level", _format_path(parts)


def _schema_messages(data: Any, schema: Mapping[str, Any]) -> list[tuple[str, str, str]]:
    """Schema violations as ``(where, field, message)``, in a deterministic order."""
    validator = jsonschema.Draft202012Validator(schema)
    found = []
    for error in validator.iter_errors(data):
        path = list(error.absolute_path)
        if error.validator == "required" and isinstance(error.instance, dict):
            # one error per missing key; name that key, e.g. operators[0].factor
            path += [k for k in error.validator_value if error.message.startswith(f"{k!r} ")][:1]
        where, field_name = _locate(data, path)
        found.append((where, field_name or "(entry)", error.message))
    return sorted(set(found))


def _load_schema(schema_path: Path, muscles: tuple[str, ...]) -> dict[str, Any]:
    """Read the schema and set its muscle enum to ``muscles``."""
    schema = _read_yaml(schema_path, what="the scenario schema")
    if not isinstance(schema, dict) or "muscle" not in schema.get("$defs", {}):
        raise ScenarioError(f"{schema_path}: not a scenario schema (no $defs.muscle)")
    schema = copy.deepcopy(schema)
    schema["$defs"]["muscle"]["enum"] = list(muscles)
    return schema


def _build_operator(config: Mapping[str, Any]) -> OperatorParams:
    """Operator dataclass from one schema-validated config entry (raises OperatorParameterError)."""
    name = config["op"]
    if name not in OPERATORS:
        raise OperatorParameterError("op", f"operator {name!r} is in the schema but not registered in code")
    params = {k: v for k, v in config.items() if k != "op"}
    return OPERATORS[name].params_type.from_config(params)


def load_scenarios(
    path: Path | str, *, muscles: Sequence[str] = MUSCLES, schema_path: Path | str | None = None
) -> ScenarioSet:
    """Load, validate and build the scenarios of a scenario file.

    Validation: the JSON schema (unknown keys, unknown operators, unknown muscles, out-of-range values), then
    semantic checks (distinct scenario names, episode order and edge width, operators registered in code).

    Args:
        path: the scenario file (``config/scenarios.yaml``).
        muscles: the model muscles operators may name (default :data:`emgsim.MUSCLES`).
        schema_path: the JSON schema (default :data:`DEFAULT_SCHEMA_PATH`).

    Returns:
        The :class:`ScenarioSet`, baseline first, then each family's levels in file order.

    Raises:
        ScenarioError: listing every problem, one per line, each naming the file, the scenario and the field.
    """
    path = Path(path)
    muscle_tuple = tuple(str(m) for m in muscles)
    if not muscle_tuple or len(set(muscle_tuple)) != len(muscle_tuple):
        raise ValueError(f"muscles must be distinct and non-empty, got {list(muscles)}")
    schema = _load_schema(Path(schema_path) if schema_path is not None else DEFAULT_SCHEMA_PATH, muscle_tuple)
    data = _read_yaml(path, what="the scenario file")
    if data is None:
        raise ScenarioError(f"{path}: the scenario file is empty (expected 'baseline' and 'families')")

    problems = _schema_messages(data, schema)
    if problems:
        raise ScenarioError(
            "\n".join(f"{path}: {where}, field '{fld}': {msg}" for where, fld, msg in problems)
        )

    base = data["baseline"]
    scenarios = [
        Scenario(
            name=base["name"],
            family=None,
            level_label=base["level_label"],
            operators=(),
            paper_condition=base.get("paper_condition"),
            description=str(base.get("description", "")).strip(),
        )
    ]
    families: dict[str, tuple[str, ...]] = {}
    errors: list[str] = []
    where_defined: dict[str, str] = {base["name"]: "baseline"}
    for family, body in data["families"].items():
        names = [base["name"]]
        for i, level in enumerate(body["levels"]):
            name = level["name"]
            here = f"families.{family}.levels[{i}]"
            if name in where_defined:
                errors.append(
                    f"{path}: scenario '{name}', field 'name': duplicate name (also {where_defined[name]})"
                )
                continue
            where_defined[name] = here
            operators = []
            for j, op_config in enumerate(level["operators"]):
                try:
                    operators.append(_build_operator(op_config))
                except OperatorParameterError as err:
                    errors.append(
                        f"{path}: scenario '{name}', field 'operators[{j}].{err.field}': {err.message}"
                    )
            scenarios.append(
                Scenario(
                    name=name,
                    family=family,
                    level_label=level["level_label"],
                    operators=tuple(operators),
                    paper_condition=level.get("paper_condition"),
                    description=str(level.get("description", "")).strip(),
                )
            )
            names.append(name)
        families[family] = tuple(names)
    if errors:
        raise ScenarioError("\n".join(errors))
    return ScenarioSet(
        scenarios=tuple(scenarios),
        families=MappingProxyType(families),
        source=path,
        muscles=muscle_tuple,
    )


# --------------------------------------------------------------------------------------------------------
# Applying a scenario
# --------------------------------------------------------------------------------------------------------


def _cycle_grid(activations: pd.DataFrame) -> CycleGrid:
    """Validate ``time_s`` / ``phase_pct`` of one cycle and return its grid."""
    for column in ("time_s", "phase_pct"):
        if column not in activations.columns:
            raise ValueError(
                f"activations: column '{column}' is missing (columns: {list(activations.columns)})"
            )
    if len(activations) < 2:
        raise ValueError(f"activations: need at least 2 samples of one cycle, got {len(activations)}")
    time_s = activations["time_s"].to_numpy(dtype=np.float64)
    phase_pct = activations["phase_pct"].to_numpy(dtype=np.float64)
    if not np.all(np.isfinite(time_s)):
        raise ValueError("activations: column 'time_s' has non-finite values")
    steps = np.diff(time_s)
    if np.any(steps <= 0.0):
        raise ValueError(
            f"activations: column 'time_s' must increase strictly (row {int(np.argmin(steps)) + 1})"
        )
    dt_s = float(np.median(steps))
    if np.max(np.abs(steps - dt_s)) > _UNIFORM_GRID_RTOL * dt_s:
        raise ValueError(
            f"activations: column 'time_s' must be a uniform grid (steps {steps.min():g}..{steps.max():g} s)"
        )
    if not np.all(np.isfinite(phase_pct)) or phase_pct.min() < 0.0 or phase_pct.max() > 100.0:
        raise ValueError("activations: column 'phase_pct' must be finite and within [0, 100]")
    if np.any(np.diff(phase_pct) < 0.0):
        raise ValueError("activations: column 'phase_pct' must not decrease within one cycle")
    return CycleGrid(time_s=time_s, phase_pct=phase_pct, dt_s=dt_s)


def _muscle_signals(
    activations: pd.DataFrame, muscles: tuple[str, ...], absent: tuple[str, ...]
) -> dict[str, np.ndarray]:
    """Validate the muscle columns (present, finite, in [0, 1], absent ones all zero) and return copies."""
    missing = [m for m in muscles if m not in activations.columns]
    if missing:
        raise ValueError(
            f"activations: muscle columns {missing} are missing (columns: {list(activations.columns)})"
        )
    unknown_absent = [m for m in absent if m not in muscles]
    if unknown_absent:
        raise ValueError(f"absent_muscles: {unknown_absent} are not model muscles {list(muscles)}")
    signals = {}
    for m in muscles:
        a = activations[m].to_numpy(dtype=np.float64, copy=True)
        if not np.all(np.isfinite(a)):
            raise ValueError(f"activations: column '{m}' has non-finite values")
        if a.min() < 0.0 or a.max() > 1.0:
            raise ValueError(
                f"activations: column '{m}' must be normalised to [0, 1], "
                f"got range [{a.min():g}, {a.max():g}]"
            )
        if m in absent and np.any(a != 0.0):
            raise ValueError(f"activations: column '{m}' is listed in absent_muscles but is not all 0.0")
        signals[m] = a
    return signals


def not_applicable_reason(scenario: Scenario, absent_muscles: Sequence[str]) -> str | None:
    """Why ``scenario`` says nothing about a participant, or ``None`` when it applies.

    A scenario does not apply when one of its operators acts only on muscles without EMG: it leaves their
    (zero) excitation unchanged (:func:`apply_scenario`), so the "impaired" simulation equals the baseline
    and scoring it would report a non-finding. Such a scenario is still simulated (and marked), but left out
    of the MQI, the cohort tables and the claims.

    Example:
        >>> s = Scenario("coact", "coactivation", "+20 %", (Scale(muscles=("TRIlong",), factor=1.2),))
        >>> not_applicable_reason(s, ["TRIlong", "BRA"])
        'operator 1 (scale) acts only on TRIlong, which has no EMG (not recorded)'
        >>> not_applicable_reason(s, ["BRA"]) is None
        True
    """
    absent = set(absent_muscles)
    for i, op in enumerate(scenario.operators, start=1):
        if op.muscles and all(m in absent for m in op.muscles):
            names = ", ".join(op.muscles)
            verb = "has" if len(op.muscles) == 1 else "have"
            return f"operator {i} ({op.op}) acts only on {names}, which {verb} no EMG (not recorded)"
    return None


def apply_scenario(
    activations: pd.DataFrame,
    scenario: Scenario,
    *,
    muscles: Sequence[str] = MUSCLES,
    absent_muscles: Sequence[str] = (),
) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Turn one cycle of baseline activations into a scenario's excitations.

    The operators are applied in order; then every muscle column is clipped to [0, 1] once. Muscles in
    ``absent_muscles`` (no EMG, exactly 0.0) are not driven by any operator (paper §2.1); what was skipped is
    recorded.

    Args:
        activations: one movement cycle: ``time_s`` (s, uniform grid), ``phase_pct`` (0-100) and one column
            per muscle in ``muscles`` (normalised activation in [0, 1]); other columns are passed through.
        scenario: the scenario to apply.
        muscles: the model muscles (default :data:`emgsim.MUSCLES`).
        absent_muscles: muscles without EMG (from the activations' metadata).

    Returns:
        ``(excitations, metadata)``: excitations with the same columns, index and time grid (muscle columns
        float64 in [0, 1]); metadata (JSON-ready) with ``scenario``, ``family``, ``level_label``,
        ``paper_condition``, ``n_samples``, ``operators`` (plain dicts, in order), ``parameters`` (per
        operator: derived values and ``skipped_absent`` muscles), ``absent_muscles`` and ``clipped_fraction``
        (per muscle: fraction of samples below 0 and above 1 before clipping).

    Raises:
        ValueError: invalid activations, or an operator naming a muscle that is not a model muscle.
    """
    muscle_tuple = tuple(muscles)
    absent = tuple(absent_muscles)
    grid = _cycle_grid(activations)
    signals = _muscle_signals(activations, muscle_tuple, absent)

    operators_applied: list[dict[str, Any]] = []
    parameters: list[dict[str, Any]] = []
    for i, op in enumerate(scenario.operators):
        unknown = [m for m in op.muscles if m not in signals]
        if unknown:
            raise ValueError(
                f"scenario '{scenario.name}', operators[{i}] ({op.op}): muscles {unknown} are not "
                f"model muscles {list(muscle_tuple)}"
            )
        spec = OPERATORS.get(op.op)
        if spec is None:
            raise ValueError(
                f"scenario '{scenario.name}', operators[{i}]: operator {op.op!r} is not registered"
            )
        changed, derived = spec.apply(signals, op, grid=grid)
        skipped = [m for m in changed if m in absent]
        for m, values in changed.items():
            if m not in absent:
                signals[m] = np.asarray(values, dtype=np.float64)
        operators_applied.append(op.to_config())
        parameters.append({**derived, "skipped_absent": skipped})

    n = len(activations)
    clipped: dict[str, dict[str, float]] = {}
    excitations = activations.copy()
    for m in muscle_tuple:
        a = signals[m]
        clipped[m] = {
            "below_0": int(np.count_nonzero(a < 0.0)) / n,
            "above_1": int(np.count_nonzero(a > 1.0)) / n,
        }
        excitations[m] = np.clip(a, 0.0, 1.0)

    reason = not_applicable_reason(scenario, absent)
    metadata = {
        "scenario": scenario.name,
        "applicable": reason is None,
        "not_applicable_reason": reason,
        "family": scenario.family,
        "level_label": scenario.level_label,
        "paper_condition": scenario.paper_condition,
        "n_samples": n,
        "operators": operators_applied,
        "parameters": parameters,
        "absent_muscles": list(absent),
        "clipped_fraction": clipped,
    }
    return excitations, metadata
