"""Files shipped inside the emgsim package: the JSON schemas and the reference data, as filesystem paths.

``src/emgsim/schemas/<name>.schema.yaml`` validates the study's configuration files (``config.yaml``, the
participants sheet, ``scenarios.yaml``, ``model.yaml``); ``src/emgsim/data/reference/`` holds the paper's
tables, the literature tables and the model reference data (see its README for attribution). Both are
package data, so they are found the same way in a checkout, an editable install and an installed wheel:
through :mod:`importlib.resources`, never through the repository layout.

The functions return real paths (``importlib.resources.as_file``), because Snakemake's ``validate`` and rule
inputs need one; for a package imported from a zip file the file is extracted once and kept until the
interpreter exits. Imports only the standard library.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
from importlib import resources
from pathlib import Path

__all__ = ["SCHEMA_SUFFIX", "schema_names", "schema_path", "reference_names", "reference_path"]

#: Suffix of a schema file: ``schema_path("model")`` is ``schemas/model.schema.yaml``.
SCHEMA_SUFFIX = ".schema.yaml"
_SCHEMAS = ("schemas",)
_REFERENCE = ("data", "reference")
_EXTRACTED = contextlib.ExitStack()  # files extracted by as_file (zip imports only); removed at exit
atexit.register(_EXTRACTED.close)


def _folder(parts: tuple[str, ...]):
    return resources.files("emgsim").joinpath(*parts)


@functools.cache
def _file(parts: tuple[str, ...], name: str) -> Path:
    folder = _folder(parts)
    resource = folder.joinpath(name)
    if "/" in name or "\\" in name or not resource.is_file():
        known = ", ".join(sorted(p.name for p in folder.iterdir() if p.is_file()))
        raise FileNotFoundError(f"emgsim package data {'/'.join(parts)}/{name}: no such file (has: {known})")
    return Path(_EXTRACTED.enter_context(resources.as_file(resource)))


def schema_names() -> list[str]:
    """Names of the bundled schemas (``claims``, ``config``, ``model``, ``participants``, ...), sorted."""
    names = (p.name for p in _folder(_SCHEMAS).iterdir())
    return sorted(n.removesuffix(SCHEMA_SUFFIX) for n in names if n.endswith(SCHEMA_SUFFIX))


def schema_path(name: str) -> Path:
    """Filesystem path of the bundled JSON schema ``name`` (e.g. ``"participants"``).

    Raises:
        FileNotFoundError: no schema of that name (the message lists the bundled files).
    """
    return _file(_SCHEMAS, f"{name}{SCHEMA_SUFFIX}")


def reference_names() -> list[str]:
    """File names in the bundled reference data (``table3.csv``, ``arm26.osim``, ...), sorted."""
    return sorted(p.name for p in _folder(_REFERENCE).iterdir() if p.is_file())


def reference_path(name: str) -> Path:
    """Filesystem path of the bundled reference file ``name`` (e.g. ``"table4.csv"``).

    Raises:
        FileNotFoundError: no reference file of that name (the message lists the bundled files).
    """
    return _file(_REFERENCE, name)
