"""Missing samples in raw trials: detection, linear interpolation of short gaps, and their report.

A run of missing samples (a *gap*) of at most ``max_gap_samples`` between two recorded samples is filled by
linear interpolation and counted in the :class:`GapReport`; a longer gap, or one touching the first or last
sample, is an :class:`~emgsim.errors.InputError` (filling it would invent data).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from emgsim.errors import InputError

#: Key of the elbow-angle channel in a :class:`GapReport`.
ANGLE: str = "angle"


@dataclass(frozen=True)
class ChannelGaps:
    """Missing samples of one channel of one trial.

    Attributes:
        channel: Channel name in the file.
        missing_samples: Number of missing samples found.
        interpolated_samples: Number of samples filled by linear interpolation (equals ``missing_samples``,
            since a trial with a gap that cannot be filled is rejected).
        gaps: ``(first_sample, length_samples)`` of every gap, 0-based sample indices, in order.
    """

    channel: str
    missing_samples: int
    interpolated_samples: int
    gaps: tuple[tuple[int, int], ...]

    @property
    def longest_gap_samples(self) -> int:
        """Length of the longest gap in samples (0 when there is none)."""
        return max((length for _, length in self.gaps), default=0)


@dataclass(frozen=True)
class GapReport:
    """Missing samples found and interpolated in one trial, per signal.

    Attributes:
        max_gap_samples: Longest gap (samples) that was allowed to be interpolated.
        channels: Signal -> :class:`ChannelGaps`; signals are the recorded muscles (model names) and
            :data:`ANGLE` for the elbow angle. Every read signal is listed, also those without gaps.
    """

    max_gap_samples: int
    channels: Mapping[str, ChannelGaps]

    @property
    def missing_samples(self) -> int:
        """Total number of missing samples over all signals."""
        return sum(c.missing_samples for c in self.channels.values())

    @property
    def interpolated_samples(self) -> int:
        """Total number of interpolated samples over all signals."""
        return sum(c.interpolated_samples for c in self.channels.values())

    def to_records(self) -> list[dict[str, object]]:
        """Rows for a table (one per signal): ``signal, channel, missing_samples, interpolated_samples,
        n_gaps, longest_gap_samples``."""
        return [
            {
                "signal": signal,
                "channel": gaps.channel,
                "missing_samples": gaps.missing_samples,
                "interpolated_samples": gaps.interpolated_samples,
                "n_gaps": len(gaps.gaps),
                "longest_gap_samples": gaps.longest_gap_samples,
            }
            for signal, gaps in self.channels.items()
        ]


# ----------------------------------------------------------------------------------------------------------
# Gaps
# ----------------------------------------------------------------------------------------------------------
def find_gaps(missing: np.ndarray) -> tuple[tuple[int, int], ...]:
    """Runs of ``True`` in a boolean mask.

    Args:
        missing: 1-D boolean mask, ``True`` where a sample is missing.

    Returns:
        ``(first_index, length)`` of every run, in order.

    Example:
        >>> find_gaps(np.array([False, True, True, False, True]))
        ((1, 2), (4, 1))
    """
    mask = np.asarray(missing, dtype=bool)
    if mask.ndim != 1:
        raise ValueError(f"expected a 1-D mask, got shape {mask.shape}")
    edges = np.diff(np.concatenate(([0], mask.view(np.int8), [0])))
    starts = np.flatnonzero(edges == 1)
    ends = np.flatnonzero(edges == -1)
    return tuple((int(s), int(e - s)) for s, e in zip(starts, ends, strict=True))


def interpolate_gaps(values: np.ndarray) -> np.ndarray:
    """Fill NaN samples by linear interpolation between the neighbouring recorded samples.

    Args:
        values: 1-D float array; NaN marks missing samples. The first and last samples must be present.

    Returns:
        A new float64 array without NaN.

    Raises:
        ValueError: the first or the last sample is missing (no neighbour to interpolate from).

    Example:
        >>> interpolate_gaps(np.array([0.0, np.nan, np.nan, 3.0]))
        array([0., 1., 2., 3.])
    """
    x = np.array(values, dtype=np.float64)
    missing = np.isnan(x)
    if not missing.any():
        return x
    if missing[0] or missing[-1]:
        raise ValueError("the first or last sample is missing; it cannot be interpolated")
    index = np.arange(x.size)
    x[missing] = np.interp(index[missing], index[~missing], x[~missing])
    return x


def _fill_channel(
    values: np.ndarray,
    *,
    channel: str,
    file: Path,
    max_gap_samples: int,
    first_line: int | None,
    end_hint: str = "",
) -> tuple[np.ndarray, ChannelGaps]:
    """Check and fill the gaps of one channel; ``first_line`` is the text line of sample 0 (or None);
    ``end_hint`` is appended to the message of a gap of 2 or more samples at the end of the trial."""

    def at(sample: int) -> dict[str, Any]:
        line = None if first_line is None else first_line + sample
        return {"file": file, "channel": channel, "sample": sample, "line": line}

    infinite = np.flatnonzero(np.isinf(values))
    if infinite.size:
        i = int(infinite[0])
        raise InputError(
            f"non-finite value {float(values[i])!r}; expected a finite number or a missing field", **at(i)
        )
    gaps = find_gaps(np.isnan(values))
    n = values.size
    for start, length in gaps:
        if start == 0 or start + length == n:
            side = "start" if start == 0 else "end"
            hint = end_hint if side == "end" and length >= 2 else ""
            raise InputError(
                f"{length} missing sample(s) at the {side} of the trial cannot be interpolated "
                f"(a recorded sample is needed on both sides); trim the recording{hint}",
                **at(start),
            )
        if length > max_gap_samples:
            raise InputError(
                f"gap of {length} missing samples (samples {start}-{start + length - 1}) is longer than "
                f"max_gap_samples={max_gap_samples}",
                **at(start),
            )
    missing = sum(length for _, length in gaps)
    filled = interpolate_gaps(values) if gaps else np.array(values, dtype=np.float64)
    report = ChannelGaps(channel=channel, missing_samples=missing, interpolated_samples=missing, gaps=gaps)
    return filled, report
