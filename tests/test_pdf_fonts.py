"""emgsim.report.pdf_fonts: font subsets from a pre-subset are matplotlib's own, byte for byte.

The reference is matplotlib's ``get_glyphs_subset`` itself (kept by ``install`` as ``pdf_fonts._original``),
on the same font and glyphs: the saved font file and the glyph map must be identical.
"""

from __future__ import annotations

import os
import random
from pathlib import Path

import matplotlib
import pytest
from fontTools.ttLib import TTFont
from matplotlib.backends import _backend_pdf_ps
from matplotlib.figure import Figure
from matplotlib.font_manager import FontPath, findfont

from emgsim.report import pdf_fonts
from emgsim.report.figures import save_figure

#: Fonts matplotlib ships, one of each kind: the study's (DejaVu Sans) and its bold, a serif and a monospaced
#: face, mathtext's STIX and Computer Modern faces (two STIX faces whose tiny cmaps and odd head timestamps
#: exposed the empty-cmap case). (Once, all 40 fonts matplotlib 3.11 ships, 12 random sets each, the
#: last-resort font included: identical but for the empty-cmap case, now excluded; docs/notes/speed.md.)
FONTS = [
    os.path.join(matplotlib.get_data_path(), "fonts", "ttf", name)
    for name in (
        "DejaVuSans.ttf",
        "DejaVuSans-Bold.ttf",
        "DejaVuSerif.ttf",
        "DejaVuSansMono.ttf",
        "STIXGeneral.ttf",
        "STIXNonUniBol.ttf",
        "STIXSizThreeSymReg.ttf",
        "cmr10.ttf",
        "cmsy10.ttf",
    )
]


@pytest.fixture(scope="module", autouse=True)
def installed():
    assert pdf_fonts.install(), "the locked matplotlib has the subsetting function pdf_fonts wraps"
    assert pdf_fonts.install()  # idempotent: still matplotlib's own underneath
    assert pdf_fonts._original is not pdf_fonts.get_glyphs_subset
    assert _backend_pdf_ps.get_glyphs_subset is pdf_fonts.get_glyphs_subset


def _font(subset_of, path: str, glyphs: list[int]) -> tuple[bytes, dict[int, int]]:
    with subset_of(FontPath(path, 0), glyphs) as result:
        return _backend_pdf_ps.font_as_file(result.font).getvalue(), dict(result.glyph_index_map)


def _wrapped(path: str, glyphs: list[int]) -> tuple[bytes, dict[int, int]]:
    """The subset through the wrapper, after a first request of the font if there was none (the pre-subset
    is used from a font's second request in a process on)."""
    if pdf_fonts._requests[(path, 0)] == 0:
        _font(pdf_fonts.get_glyphs_subset, path, [0])
    return _font(pdf_fonts.get_glyphs_subset, path, glyphs)


def _glyph_ids(path: str, text: str) -> list[int]:
    with TTFont(path, lazy=True) as font:
        cmap = font.getBestCmap()
        return sorted({font.getGlyphID(cmap[ord(c)]) for c in text})


def test_the_study_text_subsets_like_matplotlib() -> None:
    """The characters of the paper figures' labels (units, minus sign, middle dot, ligatures, ±)."""
    path = findfont("DejaVu Sans")
    texts = [
        "elbow flexion angle (deg)",
        "net elbow moment (N·m)",
        "movement cycle (%) −20 % ± 0.5",
        "ﬁ ﬂ ﬀ office–affine",
        "−",
        "MQI (0-100) Wilcoxon p = 0.031",
    ]
    for text in texts:
        glyphs = _glyph_ids(path, text)
        assert _wrapped(path, glyphs) == _font(pdf_fonts._original, path, glyphs), text


@pytest.mark.parametrize("path", FONTS, ids=[Path(p).name for p in FONTS])
def test_random_glyph_sets_of_bundled_fonts_subset_like_matplotlib(path) -> None:
    with TTFont(path, lazy=True) as font:
        cmap = font.getBestCmap()
        ranges = pdf_fonts.PRESUBSET_RANGES
        inside = sorted({font.getGlyphID(n) for c, n in cmap.items() if any(a <= c < b for a, b in ranges)})
        outside = sorted({font.getGlyphID(n) for n in cmap.values()} - set(inside))
    rng = random.Random(Path(path).name)
    cases = [[0], inside[:1], [0, *inside[-1:]]]
    cases += [rng.sample(inside, min(k, len(inside))) for k in (5, 40)]
    if outside:  # a glyph outside the pre-subset: matplotlib's own path
        cases.append(sorted(rng.sample(inside, min(3, len(inside))) + outside[:1]))
    for glyphs in cases:
        assert _wrapped(path, glyphs) == _font(pdf_fonts._original, path, glyphs), glyphs


def test_a_pdf_figure_is_byte_identical_with_and_without_the_pre_subset(tmp_path, monkeypatch) -> None:
    def figure(k: int) -> Figure:
        fig = Figure(figsize=(3, 2), layout="constrained")
        ax = fig.add_subplot()
        ax.plot([0, 1, 2], [0, k, 1], label=f"weakness −{10 * k} %")
        ax.set_xlabel("movement cycle (%)")
        ax.set_ylabel("net elbow moment (N·m)")
        ax.set_title("ﬁnal ﬂexion ± 1 SD")
        ax.legend()
        return fig

    for k in range(3):  # the first PDF takes matplotlib's path, the next ones the pre-subset
        save_figure(figure(k), tmp_path / f"with{k}.pdf")
    monkeypatch.setattr(_backend_pdf_ps, "get_glyphs_subset", pdf_fonts._original)
    monkeypatch.setattr(pdf_fonts, "install", lambda: True)
    for k in range(3):
        save_figure(figure(k), tmp_path / f"without{k}.pdf")
    for k in range(3):
        assert (tmp_path / f"with{k}.pdf").read_bytes() == (tmp_path / f"without{k}.pdf").read_bytes(), k


def test_an_unknown_matplotlib_signature_is_left_alone(monkeypatch) -> None:
    def other(fontfile, characters, fontnumber=0):  # another matplotlib's function
        raise AssertionError("not to be called")

    monkeypatch.setattr(_backend_pdf_ps, "get_glyphs_subset", other)
    assert pdf_fonts.install() is False
    assert _backend_pdf_ps.get_glyphs_subset is other
