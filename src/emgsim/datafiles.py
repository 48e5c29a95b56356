"""Deterministic table files: parquet with key-value metadata, and TSV with a fixed float format.

Every data file a rule writes goes through these functions, so that the same inputs give byte-identical files
and each file says (in its metadata) what produced it.
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

METADATA_KEY = b"emgsim"
FLOAT_FORMAT = "%.10g"


def canonical_json(obj: Any) -> str:
    """JSON with sorted keys and no insignificant white space: the same object always gives the same text."""
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), ensure_ascii=False, default=str)


def config_hash(config: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of a (resolved) configuration."""
    return hashlib.sha256(canonical_json(config).encode()).hexdigest()


@contextmanager
def atomic_path(path: Path | str) -> Iterator[Path]:
    """Write a file atomically: yield a temporary path beside ``path``, rename it into place on success.

    On any failure (a full disk, an error while rendering) the temporary file is removed and ``path`` is left
    as it was, so a reader never sees a partial file. An ``OSError`` that names no file (a failed ``write``
    or pyarrow's I/O errors) is re-raised naming ``path``, so the job's log says which output failed.

    >>> import tempfile
    >>> out = Path(tempfile.mkdtemp()) / "a.txt"
    >>> with atomic_path(out) as tmp:
    ...     _ = tmp.write_text("x")
    >>> out.read_text(), sorted(p.name for p in out.parent.iterdir())
    ('x', ['a.txt'])
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp")
    try:
        yield tmp
        os.replace(tmp, path)
    except BaseException as err:
        try:
            tmp.unlink(missing_ok=True)
        except OSError:
            pass
        if isinstance(err, OSError) and err.filename is None:
            raise OSError(err.errno, err.strerror or str(err), str(path)) from err
        raise


def write_parquet(df: pd.DataFrame, path: Path | str, *, metadata: Mapping[str, Any]) -> None:
    """Write ``df`` to parquet with ``metadata`` stored as JSON under the key ``emgsim``.

    The file is written next to its destination and renamed into place, so a failure leaves no partial file.
    """
    table = pa.Table.from_pandas(df, preserve_index=False)
    meta = dict(table.schema.metadata or {})
    meta[METADATA_KEY] = canonical_json(metadata).encode()
    table = table.replace_schema_metadata(meta)
    with atomic_path(path) as tmp:
        pq.write_table(table, tmp, compression="zstd")


def read_parquet(path: Path | str) -> tuple[pd.DataFrame, dict[str, Any]]:
    """Read a parquet file written by :func:`write_parquet`: the table and its ``emgsim`` metadata."""
    table = pq.read_table(path)
    meta = (table.schema.metadata or {}).get(METADATA_KEY)
    return table.to_pandas(), (json.loads(meta) if meta else {})


def write_tsv(df: pd.DataFrame, path: Path | str, *, float_format: str = FLOAT_FORMAT) -> None:
    """Write a TSV table with a fixed float format (deterministic text), atomically."""
    with atomic_path(path) as tmp:
        df.to_csv(tmp, sep="\t", index=False, float_format=float_format, lineterminator="\n")


def write_json(obj: Any, path: Path | str) -> None:
    """Write JSON (sorted keys, indented) atomically."""
    write_text(json.dumps(obj, sort_keys=True, indent=2, ensure_ascii=False, default=str), path)


def write_text(text: str, path: Path | str) -> None:
    """Write a text output (Markdown, key-value text), newline-terminated, atomically."""
    with atomic_path(path) as tmp:
        tmp.write_text(text if text.endswith("\n") else text + "\n")
