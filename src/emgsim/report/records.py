"""Creation records: the hash of every result file as the rule that wrote it left it (tamper evidence).

Every job of the workflow (:func:`emgsim.pipeline.runner.run_step`; the shell rule ``rulegraph`` through
``emgsim rulegraph --record``) writes, right after its step returns, one small JSON record per output file:
``results/.hashes/<path below results/>.json`` holding the rule, its wildcards, the file's SHA-256 and size.
A file edited by hand afterwards no longer matches its record, so:

- a job refuses an input under ``results/`` whose record it contradicts (:func:`changed_inputs`), before it
  computes anything from it;
- rule ``provenance`` refuses to hash a final output that contradicts its record or has none
  (:func:`check_outputs`), instead of re-hashing (laundering) the edit into a fresh manifest;
- ``emgsim audit`` reports a manifest hash that is not the one the rule wrote.

The records are deterministic (no time stamps, sorted keys, paths relative to the study folder) and are not
results: they are not listed in the manifest (:data:`emgsim.report.provenance.NOT_RESULTS`). They protect
against accidents (a table fixed by hand, a file copied in from another run), not against someone who edits
a file and its record together.

Example:
    >>> import tempfile
    >>> root = Path(tempfile.mkdtemp())
    >>> out = root / "results" / "t.tsv"
    >>> _ = out.parent.mkdir(), out.write_text("x\\n1\\n")
    >>> write_records("paper_tables", {"mode": "paper"}, [out], root=root)
    ['results/.hashes/t.tsv.json']
    >>> check_outputs({"results/t.tsv": "paper_tables"}, root=root)
    []
    >>> _ = out.write_text("x\\n2\\n")
    >>> print(check_outputs({"results/t.tsv": "paper_tables"}, root=root)[0])  # doctest: +ELLIPSIS
    results/t.tsv: changed since rule paper_tables wrote it (sha256 ... then, ... now); ...
"""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from emgsim.datafiles import write_json
from emgsim.errors import EmgsimError

#: Layout of one record file; bump when it changes.
RECORD_FORMAT = "emgsim-output-record/1"
#: Where the records live, relative to the study folder (mirrors the layout of ``results/``).
RECORDS_DIR = "results/.hashes"
#: Rules whose outputs get no record: ``provenance`` writes the manifest, itself the record of the run.
UNRECORDED_RULES = frozenset({"provenance"})
_RESULTS = "results/"
_CHUNK_BYTES = 1 << 20


class TamperedResultError(EmgsimError):
    """A result file is not what the rule that wrote it left (edited, replaced, or made outside a job)."""


@dataclass(frozen=True)
class Problem:
    """One result file that contradicts its creation record (or has none)."""

    path: str
    rule: str | None
    problem: str

    def __str__(self) -> str:
        return f"{self.path}: {self.problem}"


def _sha256(path: Path) -> str:
    digest = hashlib.sha256()
    with open(path, "rb") as fh:
        for chunk in iter(lambda: fh.read(_CHUNK_BYTES), b""):
            digest.update(chunk)
    return digest.hexdigest()


def _relative(path: Path | str, root: Path) -> str:
    base = Path(os.path.abspath(root))
    absolute = Path(os.path.normpath(base / Path(path)))
    try:
        return absolute.relative_to(base).as_posix()
    except ValueError:
        return absolute.as_posix()


def record_path(rel: str) -> str | None:
    """The record of a result file (path relative to the study folder), or None if it is not below results/.

    >>> record_path("results/tables/paper/table4.csv")
    'results/.hashes/tables/paper/table4.csv.json'
    >>> record_path("data/raw/P01/trial01.csv") is None
    True
    """
    if not rel.startswith(_RESULTS) or rel.startswith(RECORDS_DIR + "/"):
        return None
    return f"{RECORDS_DIR}/{rel[len(_RESULTS) :]}.json"


def _files(paths: Iterable[Path | str], root: Path) -> list[str]:
    """Relative paths of the files among ``paths`` (a directory stands for every file below it)."""
    found: list[str] = []
    for p in paths:
        path = Path(p) if Path(p).is_absolute() else root / p
        if path.is_dir():
            found += [_relative(f, root) for f in sorted(path.rglob("*")) if f.is_file()]
        elif path.is_file():
            found.append(_relative(path, root))
    return found


def write_records(
    rule: str, wildcards: Mapping[str, Any], outputs: Iterable[Path | str], *, root: Path | str
) -> list[str]:
    """Record the hash of every output file of a finished job (atomically, one record per file).

    Args:
        rule: The rule that wrote the files.
        wildcards: The job's wildcards (e.g. ``{"participant": "P01"}``).
        outputs: The job's output paths (relative to ``root`` or absolute); a directory stands for every file
            below it. Files outside ``results/`` get no record.
        root: The study folder (the Snakemake working directory).

    Returns:
        The records written, relative to ``root``.
    """
    base = Path(root)
    written = []
    for rel in _files(outputs, base):
        target = record_path(rel)
        if target is None:
            continue
        path = base / rel
        record = {
            "format": RECORD_FORMAT,
            "path": rel,
            "rule": rule,
            "wildcards": {str(k): str(v) for k, v in sorted(wildcards.items())},
            "sha256": _sha256(path),
            "bytes": path.stat().st_size,
        }
        write_json(record, base / target)
        written.append(target)
    return written


def read_record(rel: str, *, root: Path | str) -> dict[str, Any] | None:
    """The record of a result file, None if it has none; ``{"_unreadable": reason}`` if it cannot be read."""
    target = record_path(rel)
    if target is None:
        return None
    path = Path(root) / target
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        return None
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        return {"_unreadable": str(err)}
    if not isinstance(record, dict) or record.get("format") != RECORD_FORMAT or "sha256" not in record:
        return {"_unreadable": f"not a record of format {RECORD_FORMAT}"}
    return record


def remedy(rule: str | None) -> str:
    """What to do about a result that contradicts its record: re-run its rule, or delete it."""
    if rule:
        return f"re-run that rule (snakemake --cores 2 --forcerun {rule}) or delete the file"
    return "re-run the rule that makes it (snakemake --cores 2 --forcerun <rule>) or delete the file"


def check_file(rel: str, *, root: Path | str, producer: str | None = None, require: bool) -> Problem | None:
    """Compare one result file with its creation record.

    Args:
        rel: The file, relative to ``root``.
        root: The study folder.
        producer: The rule that makes the file (known to the workflow), if known.
        require: Whether a missing record is a problem (rule ``provenance``: every result must have one) or
            accepted (an input of an intermediate job: provenance will refuse it later, naming its rule).

    Returns:
        None when the file is what its rule wrote (or has no record and ``require`` is False).
    """
    base = Path(root)
    record = read_record(rel, root=base)
    rule = producer
    if record is None:
        if not require or record_path(rel) is None:
            return None
        return Problem(
            rel,
            rule,
            f"no record of rule {rule or '<unknown>'} writing it ({record_path(rel)} is missing: made "
            f"outside the workflow, or before creation records existed); {remedy(rule)}",
        )
    if "_unreadable" in record:
        return Problem(
            rel, rule, f"its creation record is unreadable ({record['_unreadable']}); {remedy(rule)}"
        )
    rule = str(record.get("rule") or producer or "") or None
    if producer is not None and record.get("rule") != producer:
        return Problem(
            rel,
            producer,
            f"recorded as written by rule {record.get('rule')}, but rule {producer} makes it; "
            f"{remedy(producer)}",
        )
    path = base / rel
    if not path.is_file():
        return None  # a missing file is Snakemake's business (it re-runs the rule)
    actual = _sha256(path)
    if actual != record["sha256"]:
        then = str(record["sha256"])[:12]
        return Problem(
            rel,
            rule,
            f"changed since rule {rule} wrote it (sha256 {then} then, {actual[:12]} now); {remedy(rule)}",
        )
    return None


def check_outputs(
    producers: Mapping[str, str | None], *, root: Path | str, require: bool = True
) -> list[Problem]:
    """Check result files (relative path -> the rule that makes it) against their records; a directory stands
    for every file below it."""
    base = Path(root)
    found = []
    for p, rule in producers.items():
        for rel in _files([p], base) or [_relative(p, base)]:
            problem = check_file(rel, root=base, producer=rule, require=require)
            if problem is not None:
                found.append(problem)
    return found


def changed_inputs(inputs: Iterable[Path | str], *, root: Path | str) -> list[Problem]:
    """The inputs of a job (under ``results/``) that contradict their creation records (no record: accepted
    here; rule ``provenance`` requires one)."""
    base = Path(root)
    found = []
    for rel in _files(inputs, base):
        problem = check_file(rel, root=base, require=False)
        if problem is not None:
            found.append(problem)
    return found


def refuse(problems: list[Problem], *, what: str) -> None:
    """Raise one :class:`TamperedResultError` (one line) for ``problems``: the first named in full, the number
    of the others and their paths.

    Raises:
        TamperedResultError: if ``problems`` is not empty.
    """
    if not problems:
        return
    first, rest = problems[0], problems[1:]
    more = ""
    if rest:
        names = ", ".join(p.path for p in rest[:5]) + (", ..." if len(rest) > 5 else "")
        more = f" (and {len(rest)} more {what}: {names})"
    raise TamperedResultError(f"{first}{more}")


def remove_outputs(outputs: Iterable[Path | str], *, root: Path | str) -> list[str]:
    """Remove a failed job's outputs: each file (or directory's files), the ``<file>.tmp`` a writer may have
    left beside it, and its record. Errors are ignored (the disk may be full or read-only).

    Returns:
        The paths removed, relative to ``root``.
    """
    base = Path(root)
    removed = []
    for p in outputs:
        path = Path(p) if Path(p).is_absolute() else base / p
        files = sorted(f for f in path.rglob("*") if f.is_file()) if path.is_dir() else [path]
        for f in files:
            rel = _relative(f, base)
            target = record_path(rel)
            candidates = [f, f.with_name(f.name + ".tmp")] + ([base / target] if target else [])
            for c in candidates:
                try:
                    if c.is_file() or c.is_symlink():
                        c.unlink()
                        removed.append(_relative(c, base))
                except OSError:
                    pass
    return removed
