"""PDF figures' font subsets made from a pre-subset of the font: matplotlib's own bytes, faster.

A PDF figure embeds, as a TrueType (Type 42) font, the subset of each font its text uses: matplotlib's
``_backend_pdf_ps.get_glyphs_subset`` subsets the whole font file with fontTools for every PDF, and fontTools
parses the font's layout tables (DejaVu Sans: ~6,000 glyphs, large GSUB/GPOS) each time. Measured in the
study's ``paper_figures`` jobs (22 PDFs, 40-42 subsets each): 7.2-8.3 of their 22-27 CPU-s, 0.1-0.2 s per
subset of a few dozen glyphs.

fontTools keeps the closure of the requested glyphs and prunes every table to it, so subsetting a font that
was first subset to a larger set of requested glyphs gives the same font. :func:`install` makes matplotlib's
function do that: from a font's second subset in a process on, the font is subset once to the glyphs it maps
from :data:`PRESUBSET_RANGES`, and each request inside that set is subset from the small font instead, both
times by matplotlib's own function (its options, its table list): 1.85 CPU-s for a job's subsets. Two cases
would give a different font and go to matplotlib unchanged: a glyph outside the pre-subset's *requested*
glyphs (one it holds only through a closure has lost its cmap entries), and a request of no glyph with a
code point (fontTools then keeps the font's own first/last character indices in OS/2, which the pre-subset
changed).
Measured: byte-identical fonts and glyph maps for every subset of the study's figures, the study's 44 PDFs
unchanged, and random glyph sets of all 40 fonts matplotlib ships (``tests/test_pdf_fonts.py`` keeps nine).
Only matplotlib 3.11's signature is wrapped; another matplotlib is left alone (:func:`install` returns False).
"""

from __future__ import annotations

import functools
import inspect
import io
import threading
from collections import Counter
from collections.abc import Iterable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any

#: Code points whose glyphs the pre-subset keeps: Basic Latin to Latin Extended-A, Greek, General
#: Punctuation (dashes, ·, ‰), arrows and mathematical operators (−, ±, ≤, ×), and the Latin ligatures (ﬀ, ﬁ,
#: ﬂ) that matplotlib's text shaping substitutes. Half-open ranges.
PRESUBSET_RANGES: tuple[tuple[int, int], ...] = (
    (0x0020, 0x0180),
    (0x0370, 0x0400),
    (0x2000, 0x2070),
    (0x2190, 0x2300),
    (0xFB00, 0xFB07),
)

_lock = threading.Lock()
_requests: Counter[tuple[str, int]] = Counter()
_original: Any = None


class _InMemoryFont(io.BytesIO):
    """A font file in memory, with the face index matplotlib's subsetter reads of a ``FontPath``."""

    face_index = 0


@dataclass(frozen=True)
class _Presubset:
    data: bytes  # the pre-subset font file
    # the glyphs mapped from the code points of PRESUBSET_RANGES (original ids): with .notdef, its request
    mapped: frozenset[int]
    to_presubset: dict[int, int]  # original glyph id -> its id in the pre-subset (closure glyphs included)
    to_original: dict[int, int]  # the inverse


@functools.cache
def _presubset(path: str, face_index: int) -> _Presubset:
    """The font at ``path`` subset to the glyphs of :data:`PRESUBSET_RANGES`, by matplotlib's function."""
    from fontTools.ttLib import TTFont
    from matplotlib.backends import _backend_pdf_ps
    from matplotlib.font_manager import FontPath

    with TTFont(path, fontNumber=face_index, lazy=True) as font:
        cmap = font.getBestCmap() or {}
        names = (cmap.get(code) for lo, hi in PRESUBSET_RANGES for code in range(lo, hi))
        mapped = {font.getGlyphID(name) for name in names if name is not None}
    with _original(FontPath(path, face_index), sorted(mapped | {0})) as result:
        data = _backend_pdf_ps.font_as_file(result.font).getvalue()
        to_presubset = dict(result.glyph_index_map)
    return _Presubset(
        data=data,
        mapped=frozenset(mapped),
        to_presubset=to_presubset,
        to_original={new: old for old, new in to_presubset.items()},
    )


@contextmanager
def get_glyphs_subset(fontfile: Any, glyphs: Iterable[int]) -> Iterator[Any]:
    """matplotlib's ``get_glyphs_subset(fontfile, glyphs)``, from the pre-subset where that gives its font."""
    from matplotlib.backends._backend_pdf_ps import SubsetResults

    glyphs = list(glyphs)
    key = (str(fontfile), int(getattr(fontfile, "face_index", 0)))
    with _lock:
        _requests[key] += 1
        # a process that embeds the font once pays no pre-subset
        pre = _presubset(*key) if _requests[key] > 1 else None
    if pre is None or not pre.mapped.issuperset(set(glyphs) - {0}) or pre.mapped.isdisjoint(glyphs):
        with _original(fontfile, glyphs) as result:
            yield result
        return
    with _original(_InMemoryFont(pre.data), [pre.to_presubset[g] for g in glyphs]) as result:
        yield SubsetResults(
            result.font, {pre.to_original[old]: new for old, new in result.glyph_index_map.items()}
        )


def install() -> bool:
    """Make matplotlib's PDF and PS backends subset fonts through :func:`get_glyphs_subset` (idempotent).

    Returns whether it is installed: False (matplotlib left alone) for a matplotlib whose subsetting function
    does not have the 3.11 signature ``get_glyphs_subset(fontfile, glyphs)`` with ``SubsetResults``.
    """
    global _original
    from matplotlib.backends import _backend_pdf_ps

    with _lock:
        if _backend_pdf_ps.get_glyphs_subset is get_glyphs_subset:
            return True
        function = _backend_pdf_ps.get_glyphs_subset
        try:
            parameters = list(inspect.signature(function).parameters)
        except (TypeError, ValueError):
            return False
        if parameters != ["fontfile", "glyphs"] or not hasattr(_backend_pdf_ps, "SubsetResults"):
            return False
        _original = function
        _backend_pdf_ps.get_glyphs_subset = get_glyphs_subset
        return True
