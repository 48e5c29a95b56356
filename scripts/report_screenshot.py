"""Render the Snakemake report in headless Chromium and check that the screenshot is not blank.

Usage (after ``snakemake --report results/report.html``)::

    python scripts/report_screenshot.py [results/report.html] [--out results/report.png]

Exit status 0: the page rendered (the screenshot has content); 1: the screenshot is blank (the report's
JavaScript did not render, e.g. a broken report); 2: no Chromium found or Chromium failed. Chromium is
Debian's ``chromium`` package (``apt-get install chromium``); ``CHROMIUM`` may name another binary.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

CANDIDATES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
#: A rendered report page has far more than this fraction of non-background pixels (the Snakemake report's
#: side bar alone is ~20 % of a 1280 px wide page); a page whose JavaScript failed is uniformly white.
MIN_CONTENT_FRACTION = 0.02
#: ... and more distinct colours than a blank page or a single solid box (anti-aliased text gives hundreds).
MIN_DISTINCT_COLOURS = 16


def find_chromium() -> str | None:
    """Path of a Chromium binary: ``$CHROMIUM`` if set, else the first of :data:`CANDIDATES` on PATH."""
    env = os.environ.get("CHROMIUM")
    if env:
        return shutil.which(env) or (env if Path(env).is_file() else None)
    for name in CANDIDATES:
        found = shutil.which(name)
        if found:
            return found
    return None


def screenshot(
    html: Path,
    out: Path,
    *,
    chromium: str,
    width_px: int = 1280,
    height_px: int = 900,
    js_budget_ms: int = 15000,
    timeout_s: float = 120.0,
) -> subprocess.CompletedProcess:
    """Screenshot ``html`` with headless Chromium into the PNG ``out``.

    Args:
        html: The HTML file.
        out: PNG to write.
        chromium: Chromium binary.
        width_px, height_px: Window size in pixels.
        js_budget_ms: Virtual time given to the page's JavaScript before the screenshot (ms).
        timeout_s: Wall-clock limit of the Chromium process (s).

    Returns:
        The finished process (its stderr holds Chromium's messages).
    """
    with tempfile.TemporaryDirectory(prefix="emgsim-chromium-") as profile:
        return subprocess.run(
            [
                chromium,
                "--headless",
                "--no-sandbox",  # needed when run as root (containers, CI)
                "--disable-gpu",
                "--disable-dev-shm-usage",
                "--hide-scrollbars",
                f"--user-data-dir={profile}",
                f"--window-size={width_px},{height_px}",
                f"--virtual-time-budget={js_budget_ms}",
                f"--screenshot={out.resolve()}",
                html.resolve().as_uri(),
            ],
            capture_output=True,
            text=True,
            timeout=timeout_s,
            check=False,
        )


def content_stats(png: Path) -> tuple[float, int]:
    """Fraction of pixels differing from the most common (background) colour, and number of distinct colours.

    Args:
        png: A PNG image.

    Returns:
        ``(content_fraction, n_colours)``.
    """
    import matplotlib.image as mpimg

    img = mpimg.imread(png)
    rgb = np.round(np.asarray(img)[..., :3] * 255).astype(np.uint8).reshape(-1, 3)
    colours, counts = np.unique(rgb, axis=0, return_counts=True)
    background = counts.max()
    return float(1.0 - background / rgb.shape[0]), int(len(colours))


def is_blank(png: Path) -> bool:
    """Whether a screenshot has (almost) no content: see MIN_CONTENT_FRACTION and MIN_DISTINCT_COLOURS."""
    fraction, n_colours = content_stats(png)
    return fraction < MIN_CONTENT_FRACTION or n_colours < MIN_DISTINCT_COLOURS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter
    )
    parser.add_argument("html", nargs="?", default="results/report.html")
    parser.add_argument("--out", default=None, help="PNG to write (default: next to the HTML, .png)")
    args = parser.parse_args(argv)
    html = Path(args.html)
    if not html.is_file():
        print(f"error: {html}: no such report (run snakemake --report {html})", file=sys.stderr)
        return 2
    chromium = find_chromium()
    if chromium is None:
        print("error: no Chromium found (apt-get install chromium, or set CHROMIUM)", file=sys.stderr)
        return 2
    out = Path(args.out) if args.out else html.with_suffix(".png")
    proc = screenshot(html, out, chromium=chromium)
    if proc.returncode != 0 or not out.is_file():
        print(f"error: {chromium} failed ({proc.returncode}): {proc.stderr[-2000:]}", file=sys.stderr)
        return 2
    fraction, n_colours = content_stats(out)
    verdict = "BLANK" if is_blank(out) else "rendered"
    print(f"{out}: {verdict} ({fraction:.1%} non-background pixels, {n_colours} colours)")
    return 1 if verdict == "BLANK" else 0


if __name__ == "__main__":
    sys.exit(main())
