"""Start-up (and the end) of emgsim's own processes: the Snakefile, every job (``workflow/scripts/run.py``)
and the CLI.

``jsonschema`` (which validates every config file) imports the optional format checker ``rfc3987_syntax``
whenever it is installed; it is, for ``jupyter_server`` (via ``jupyter-events``'
``jsonschema[format-nongpl]``), and importing it compiles its Lark grammars: measured 2.0 of the 2.3 CPU-s
that ``import emgsim.config`` costs, paid again by each of a study's ~100 job processes (issue 17).
emgsim's schemas use no ``format`` keyword and validate without a format checker, so the checker is never
used. :func:`skip_unused_format_checkers` marks that module unavailable in the calling process only, which
is what jsonschema does when it is not installed (the ``iri`` formats are then not checked); Jupyter's own
processes are not affected.

:func:`cancel_pending_timers` ends a Snakemake run without waiting for its scheduler's re-evaluation timers
(``max-jobs-per-timespan`` in ``profiles/default/config.yaml``): Python waits for every pending
``threading.Timer`` before a process exits, up to one timespan (5 s) for nothing.
"""

from __future__ import annotations

import sys
import threading

#: Optional format checkers of jsonschema that emgsim never uses and that are slow to import.
UNUSED_FORMAT_CHECKERS: tuple[str, ...] = ("rfc3987_syntax",)


def skip_unused_format_checkers() -> None:
    """Make ``import jsonschema`` skip :data:`UNUSED_FORMAT_CHECKERS` in this process.

    Call it before jsonschema is first imported (it has no effect after). A module already imported is
    left alone.
    """
    for name in UNUSED_FORMAT_CHECKERS:
        sys.modules.setdefault(name, None)  # type: ignore[assignment]


def cancel_pending_timers() -> int:
    """Cancel every pending ``threading.Timer`` of this process; returns how many were cancelled.

    For the Snakefile's ``onsuccess``/``onerror`` handlers: Snakemake's job scheduler leaves timers that would
    only re-evaluate a schedule that has ended, and a non-daemon timer keeps the process alive until it fires.
    """
    timers = [t for t in threading.enumerate() if isinstance(t, threading.Timer) and t.is_alive()]
    for timer in timers:
        timer.cancel()
    return len(timers)
