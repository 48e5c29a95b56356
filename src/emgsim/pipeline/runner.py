"""Glue between Snakemake and the steps: the calling convention, log redirection, user-facing errors.

Every rule with a ``script:`` runs the one entry script ``workflow/scripts/run.py``, which calls
:func:`run_rule`: it looks up the rule's step (:func:`emgsim.pipeline.rules.step_for_rule`) and runs it with
:func:`run_step`. A step is called with keyword arguments only, the same for every rule::

    step(inputs=..., outputs=..., params=..., wildcards=..., config=...)

(Snakemake's ``input``, ``output``, ``params``, ``wildcards`` and ``config`` of the job), so a step can be
called without Snakemake by passing any objects with the same named attributes (e.g.
``types.SimpleNamespace``).
"""

from __future__ import annotations

import errno
import logging
import os
import sys
from collections.abc import Callable, Mapping
from pathlib import Path
from types import SimpleNamespace
from typing import Any, Protocol

from emgsim.errors import EmgsimError

#: A job's named files or values: Snakemake's ``snakemake.io.Namedlist`` (access by name, e.g.
#: ``inputs.activations``, or by position), or any object with those attributes.
Named = Any


class RuleStep(Protocol):
    """The calling convention of a rule's step (see the module docstring)."""

    def __call__(
        self, *, inputs: Named, outputs: Named, params: Named, wildcards: Named, config: Mapping[str, Any]
    ) -> None: ...


def _paths(named: Named) -> list[str]:
    """The file paths of a job's inputs or outputs (a Snakemake Namedlist, or any object's attributes)."""
    values = list(vars(named).values()) if isinstance(named, SimpleNamespace) else list(named)
    found: list[str] = []
    for v in values:
        if isinstance(v, str | os.PathLike):
            found.append(os.fspath(v))
        elif isinstance(v, list | tuple):
            found += [os.fspath(x) for x in v if isinstance(x, str | os.PathLike)]
    return found


def _wildcards(named: Named) -> dict[str, str]:
    items = vars(named).items() if isinstance(named, SimpleNamespace) else named.items()
    return {str(k): str(v) for k, v in items}


def _shown(filename: Any) -> str:
    """A file named in an error: relative to the working directory (the study folder) when below it."""
    name = os.fsdecode(filename) if isinstance(filename, str | bytes | os.PathLike) else str(filename)
    if os.path.isabs(name):
        rel = os.path.relpath(name)
        if not rel.startswith(os.pardir):
            return Path(rel).as_posix()
    return name


def describe_os_error(err: OSError) -> str:
    """One line for an operating-system error of a job: the file, the reason and the errno.

    >>> import errno
    >>> describe_os_error(OSError(errno.ENOSPC, "No space left on device", "results/a.parquet"))
    'results/a.parquet: No space left on device (errno 28 ENOSPC); free disk space, then re-run'
    """
    where = _shown(err.filename) if err.filename is not None else "(no file named)"
    if err.filename2 is not None:
        where += f" -> {_shown(err.filename2)}"
    reason = " ".join(str(err.strerror or err).split())
    code = f" (errno {err.errno} {errno.errorcode.get(err.errno, '?')})" if err.errno is not None else ""
    hint = "; free disk space, then re-run" if err.errno in (errno.ENOSPC, errno.EDQUOT) else ""
    return f"{where}: {reason}{code}{hint}"


def _say(stream: Any, line: str) -> None:
    """Write one line to the job's log, even if the disk is full (then the line is lost, not the job)."""
    try:
        print(line, file=stream)
        stream.flush()
    except (OSError, ValueError):
        pass


#: The start of the last line of a successful job's log (:func:`resources_line`); ``benchmarks/study.py``
#: sums the CPU-s by rule from it.
RESOURCES_PREFIX = "resources:"


def resources_line(rule: str) -> str:
    """The job's own CPU time and peak memory so far, as one log line.

    CPU-s of this process since it started (the interpreter, the imports, the step) and of its children that
    have ended (e.g. the notebook kernels), from ``getrusage`` at the end of the step: exact, where
    Snakemake's benchmark files sample ``cpu_time`` only every 30 s after the first 15 s. Peak memory: the
    larger of this process's and its largest child's resident set (Snakemake's ``max_rss`` sums the process
    tree at its peak).
    """
    import resource

    me, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    user, system = me.ru_utime + children.ru_utime, me.ru_stime + children.ru_stime
    per_unit = 1 if sys.platform == "darwin" else 1024  # ru_maxrss: bytes on macOS, KiB on Linux
    peak_mb = max(me.ru_maxrss, children.ru_maxrss) * per_unit / 1e6
    return (
        f"{RESOURCES_PREFIX} rule {rule}: {user + system:.2f} CPU-s (user {user:.2f}, system {system:.2f}; "
        f"this process and its ended children, getrusage), peak memory {peak_mb:.0f} MB"
    )


def run_step(step: RuleStep, smk: Any) -> None:
    """Run a rule's step on the Snakemake job ``smk`` with the job's log file as stderr.

    Before the step, every input under ``results/`` is checked against its creation record (a result edited
    since its rule wrote it is refused, naming the file and the rule: :mod:`emgsim.report.records`); after the
    step, the hash of every output is recorded (not for rule ``provenance``, whose manifest is the record).

    A user's mistake (an :class:`~emgsim.errors.EmgsimError`: bad input file, bad config value, a tampered
    result) or an operating-system error (a full disk, a read-only folder: file and errno named) is printed as
    one clear line, to the log and to the terminal, the job's partial outputs are removed and the job fails
    with exit code 1; anything else is a bug and keeps its traceback. A job that succeeds ends its log with
    :func:`resources_line`.
    """
    from emgsim.report.records import UNRECORDED_RULES, changed_inputs, refuse, remove_outputs, write_records

    if smk is None:
        raise SystemExit("this script is run by Snakemake (snakemake --cores 2)")
    log_path = smk.log[0] if len(smk.log) else None
    try:
        stream = open(log_path, "w") if log_path else sys.stderr  # noqa: SIM115
    except OSError as err:
        print(f"error in rule {smk.rule}: cannot open its log: {describe_os_error(err)}", file=sys.__stderr__)
        stream = sys.stderr
    logging.basicConfig(
        stream=stream, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s", force=True
    )
    saved_stderr, sys.stderr = sys.stderr, stream
    root = Path.cwd()
    outputs = _paths(smk.output)
    message = None
    try:
        refuse(changed_inputs(_paths(smk.input), root=root), what="changed inputs")
        step(
            inputs=smk.input,
            outputs=smk.output,
            params=smk.params,
            wildcards=smk.wildcards,
            config=smk.config,
        )
        if smk.rule not in UNRECORDED_RULES:
            write_records(smk.rule, _wildcards(smk.wildcards), outputs, root=root)
        _say(stream, resources_line(smk.rule))
    except EmgsimError as err:
        message = str(err)
    except OSError as err:
        message = describe_os_error(err)
    except BaseException:
        remove_outputs(outputs, root=root)
        raise
    finally:
        if message is not None:
            remove_outputs(outputs, root=root)
            _say(stream, f"error: {message}")
            if stream is not sys.__stderr__:
                _say(sys.__stderr__, f"error in rule {smk.rule}: {message}")
        sys.stderr = saved_stderr
        if stream is not saved_stderr and stream is not sys.__stderr__:
            logging.basicConfig(stream=sys.__stderr__, force=True)
            try:
                stream.close()
            except OSError:
                pass  # a full disk: the line went to the terminal; closed anyway (no exit code 120)
    if message is not None:
        raise SystemExit(1)


def run_rule(smk: Any) -> None:
    """Run the step of the Snakemake job ``smk``'s rule (``smk.rule``) with :func:`run_step`."""
    from emgsim.pipeline.rules import step_for_rule

    if smk is None:
        raise SystemExit("this script is run by Snakemake (snakemake --cores 2)")
    run_step(step_for_rule(smk.rule), smk)


def load_or_exit(load: Callable[..., Any], *args: Any, **kwargs: Any) -> Any:
    """Call a config/sheet loader at workflow start; a user's mistake ends the run with one clear line.

    Used in ``workflow/rules/common.smk``: an :class:`~emgsim.errors.EmgsimError` (it names the file, the row
    and the field) is printed to stderr and Snakemake stops with exit code 1 before any job runs.
    """
    try:
        return load(*args, **kwargs)
    except EmgsimError as err:
        print(f"error: {err}", file=sys.stderr)
        raise SystemExit(1) from None
