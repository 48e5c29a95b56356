"""Deterministic rendering of any table to csv, Markdown or LaTeX (:func:`render_table`).

Owns number formatting and escaping only; imports nothing from the study.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping

import numpy as np
import pandas as pd

# ----------------------------------------------------------------------------------------------------------
# rendering


_TEX_ESCAPES = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
}


def _format_cell(value: object, decimals: int, na_rep: str) -> str:
    """One cell as text: floats with fixed decimals, NaN as ``na_rep``, booleans as yes/no."""
    if value is None:
        return na_rep
    if isinstance(value, bool | np.bool_):
        return "yes" if value else "no"
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        if math.isnan(value):
            return na_rep
        text = f"{float(value):.{decimals}f}"
        return "0" + text[2:] if text.startswith("-0") and float(text) == 0 else text
    return str(value)


def render_table(
    df: pd.DataFrame,
    fmt: str,
    *,
    decimals: int | Mapping[str, int] = 3,
    na_rep: str = "",
    caption: str | None = None,
) -> str:
    """Render a table as csv, Markdown or LaTeX (booktabs) text; same input -> identical text.

    Args:
        df: the table (the index is not rendered).
        fmt: ``"csv"``, ``"md"`` or ``"tex"``.
        decimals: decimals of float cells, one number or per column (default 3 for unlisted columns).
        na_rep: text of missing values.
        caption: optional caption (Markdown: a bold line above; LaTeX: a comment line; csv: ignored).

    Returns:
        The rendered table, ending with a newline.

    Example:
        >>> df = pd.DataFrame({"condition": ["healthy"], "peak_flexion_deg": [85.18]})
        >>> print(render_table(df, "md", decimals=1), end="")
        | condition | peak_flexion_deg |
        |---|---:|
        | healthy | 85.2 |
    """
    if fmt not in ("csv", "md", "tex"):
        raise ValueError(f"render_table: fmt must be 'csv', 'md' or 'tex', got {fmt!r}")
    columns = [str(c) for c in df.columns]

    def dec(c: str) -> int:
        return decimals if isinstance(decimals, int) else int(decimals.get(c, 3))

    cells = [
        [_format_cell(v, dec(c), na_rep) for c, v in zip(columns, row, strict=True)]
        for row in df.itertuples(index=False, name=None)
    ]
    if fmt == "csv":
        buf = io.StringIO()
        writer = csv.writer(buf, lineterminator="\n")
        writer.writerow(columns)
        writer.writerows(cells)
        return buf.getvalue()
    numeric = [
        pd.api.types.is_numeric_dtype(df[c]) and not pd.api.types.is_bool_dtype(df[c]) for c in df.columns
    ]
    if fmt == "md":

        def md(text: str) -> str:
            return text.replace("|", r"\|").replace("\n", " ")

        lines = [f"**{caption}**", ""] if caption else []
        lines.append("| " + " | ".join(md(c) for c in columns) + " |")
        lines.append("|" + "|".join("---:" if n else "---" for n in numeric) + "|")
        lines += ["| " + " | ".join(md(x) for x in row) + " |" for row in cells]
        return "\n".join(lines) + "\n"

    def tex(text: str) -> str:
        return "".join(_TEX_ESCAPES.get(ch, ch) for ch in text)

    spec = "".join("r" if n else "l" for n in numeric)
    lines = [f"% {caption}"] if caption else []
    lines += [f"\\begin{{tabular}}{{{spec}}}", "\\toprule", " & ".join(tex(c) for c in columns) + r" \\"]
    lines.append("\\midrule")
    lines += [" & ".join(tex(x) for x in row) + r" \\" for row in cells]
    lines += ["\\bottomrule", "\\end{tabular}"]
    return "\n".join(lines) + "\n"
