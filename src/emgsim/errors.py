"""Error classes of emgsim.

Every error the package raises on purpose derives from :class:`EmgsimError`, itself a :class:`ValueError`, so
callers can catch either. Each pipeline stage has its own subclass so that a message can be traced to the
stage that rejected the data.

:class:`InputError` additionally carries *where* the problem is (file, participant row, column, line, channel,
sample index) as attributes and builds its message from them, so every message names the file and the field.

Example:
    >>> err = InputError("expected a number, got 'abc'", file="data/raw/P01/trial01.csv", line=12,
    ...                  column="EMG1")
    >>> str(err)
    "data/raw/P01/trial01.csv: line 12, column 'EMG1': expected a number, got 'abc'"
    >>> isinstance(err, ValueError)
    True
"""

from __future__ import annotations

from collections.abc import Sequence
from os import PathLike

__all__ = [
    "excerpt",
    "names_excerpt",
    "EmgsimError",
    "ConfigError",
    "InputError",
    "PreprocessingError",
    "ModelError",
    "SimulationError",
]


def excerpt(text: object, limit: int = 60) -> str:
    """A short, escaped excerpt of file content for an error message: ``repr`` of at most ``limit``
    characters, with ``...`` when cut, so that a message never echoes more than a fragment of a file, and
    control characters or escape sequences in it are shown, not interpreted by the terminal.

    Example:
        >>> excerpt("root:x:0:0:root:/root:/bin/bash", limit=10)
        "'root:x:0:0'..."
        >>> print(excerpt(chr(27) + '[2J'))
        '\\x1b[2J'
    """
    value = str(text)
    return repr(value[:limit]) + ("..." if len(value) > limit else "")


def names_excerpt(names: Sequence[object], limit: int = 12, name_limit: int = 40) -> str:
    """The names of a file's columns or channels for an error message: at most ``limit`` of them, a name
    that is long or holds non-printable characters shown as :func:`excerpt`, and how many were left out, so a
    garbled or binary header is never echoed whole.

    Example:
        >>> names_excerpt(["time", "BIC", "TRI"])
        'time, BIC, TRI'
        >>> names_excerpt([f"c{i}" for i in range(20)], limit=3)
        'c0, c1, c2, ... (17 more)'
        >>> print(names_excerpt(["ok", chr(27) + "[2J"]))
        ok, '\\x1b[2J'
    """
    shown = [
        str(n) if len(str(n)) <= name_limit and str(n).isprintable() else excerpt(n, name_limit)
        for n in list(names)[:limit]
    ]
    more = f", ... ({len(names) - limit} more)" if len(names) > limit else ""
    return ", ".join(shown) + more


class EmgsimError(ValueError):
    """Base class of all errors raised on purpose by emgsim (a ``ValueError``)."""


class ConfigError(EmgsimError):
    """A configuration value (``config/*.yaml`` or a keyword argument taken from it) is invalid."""


class PreprocessingError(EmgsimError):
    """EMG preprocessing (paper §2.2) cannot proceed, e.g. the sampling rate is too low for the band-pass."""


class ModelError(EmgsimError):
    """The musculoskeletal model (paper §2.3) is inconsistent or cannot be built."""


class SimulationError(EmgsimError, RuntimeError):
    """A forward-dynamics simulation (paper §2.3, §2.6) failed or produced non-physical results (also a
    ``RuntimeError``: the integrator failing on valid input is a run-time failure)."""


class InputError(EmgsimError):
    """Raw input (the participants sheet or a raw trial file) is malformed or inconsistent.

    Args:
        problem: What is wrong and what was expected, e.g. ``"expected a number, got 'abc'"``.
        file: The offending file (sheet or trial).
        participant: Participant id of the sheet row concerned.
        row: 1-based data-row number in the participants sheet (header excluded).
        line: 1-based line number in a text file (header included).
        column: Column (sheet column or file column / channel name).
        channel: Channel name inside a trial file (when different from ``column``).
        sample: 0-based sample index inside a trial.

    The location fields are kept as attributes of the same names; ``problem`` is the bare description.
    """

    def __init__(
        self,
        problem: str,
        *,
        file: str | PathLike[str] | None = None,
        participant: str | None = None,
        row: int | None = None,
        line: int | None = None,
        column: str | None = None,
        channel: str | None = None,
        sample: int | None = None,
    ) -> None:
        self.problem = problem
        self.file = None if file is None else str(file)
        self.participant = participant
        self.row = row
        self.line = line
        self.column = column
        self.channel = channel
        self.sample = sample
        super().__init__(self._format())

    def _format(self) -> str:
        where: list[str] = []
        if self.row is not None:
            where.append(f"row {self.row}")
        if self.participant is not None:
            where.append(
                f"participant {self.participant!r}"
                if self.row is None
                else f"(participant {self.participant!r})"
            )
        if self.line is not None:
            where.append(f"line {self.line}")
        if self.column is not None:
            where.append(f"column {self.column!r}")
        if self.channel is not None:
            where.append(f"channel {self.channel!r}")
        if self.sample is not None:
            where.append(f"sample {self.sample}")
        # Separate the location items with commas, but keep "row 3 (participant 'P01')" together.
        location = ", ".join(_join_parenthesised(where))
        prefix = f"{self.file}: " if self.file is not None else ""
        return f"{prefix}{location + ': ' if location else ''}{self.problem}"

    def __reduce__(self):  # noqa: D105 - keep the keyword fields when pickled (e.g. across processes)
        fields = {
            "file": self.file,
            "participant": self.participant,
            "row": self.row,
            "line": self.line,
            "column": self.column,
            "channel": self.channel,
            "sample": self.sample,
        }
        return (_rebuild_input_error, (type(self), self.problem, fields))


def _join_parenthesised(parts: list[str]) -> list[str]:
    """Attach items starting with ``(`` to the preceding one: ``row 3 (participant 'P01')`` stays whole."""
    out: list[str] = []
    for part in parts:
        if part.startswith("(") and out:
            out[-1] = f"{out[-1]} {part}"
        else:
            out.append(part)
    return out


def _rebuild_input_error(cls: type[InputError], problem: str, fields: dict[str, object]) -> InputError:
    """Unpickle helper for :class:`InputError`."""
    return cls(problem, **fields)  # type: ignore[arg-type]
