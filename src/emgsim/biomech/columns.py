"""Named float columns without pandas: what a single simulation reads and returns before it is a DataFrame.

:func:`emgsim.biomech.sto.read_sto_columns` and :meth:`emgsim.biomech.simulate.Simulator.run_columns` return
:class:`Columns`; ``read_sto`` and ``Simulator.run`` return the same data as a ``pandas.DataFrame``
(:meth:`Columns.to_frame`). pandas (with pyarrow) is about 0.3 s of a fresh process's imports, more than a
whole simulation takes, so a script that only needs arrays (``benchmarks/bench_engine.py``'s whole-process
run) does not import it; the study's jobs use the DataFrames.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:
    import pandas as pd


@dataclass(frozen=True)
class Columns:
    """A table of float64 columns: ``values[:, j]`` is the column ``names[j]``.

    Attributes:
        names: the column labels, in order, without duplicates.
        values: ``(rows, len(names))`` float64 array.
        attrs: metadata, as ``DataFrame.attrs`` of :meth:`to_frame` (the same dictionary).
    """

    names: tuple[str, ...]
    values: np.ndarray
    attrs: dict[str, Any] = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.values.ndim != 2 or self.values.shape[1] != len(self.names):
            raise ValueError(f"values of shape {self.values.shape} for {len(self.names)} column names")
        if len(set(self.names)) != len(self.names):
            raise ValueError(f"duplicate column names in {self.names}")

    def __getitem__(self, name: str) -> np.ndarray:
        """The column ``name`` (a view into :attr:`values`)."""
        try:
            return self.values[:, self.names.index(name)]
        except ValueError:
            raise KeyError(name) from None

    def __contains__(self, name: object) -> bool:
        return name in self.names

    def to_frame(self) -> pd.DataFrame:
        """The same table as a ``pandas.DataFrame`` (one float64 block; ``attrs`` copied over)."""
        import pandas as pd  # noqa: PLC0415 - only when a frame is asked for (module docstring)

        df = pd.DataFrame(self.values, columns=list(self.names))
        df.attrs.update(self.attrs)
        return df
