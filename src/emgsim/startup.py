"""Start-up (and the end) of emgsim's own processes: the Snakefile, every job (``workflow/scripts/run.py``)
and the CLI.

``jsonschema`` (which validates every config file) imports the optional format checker ``rfc3987_syntax``
whenever it is installed; it is, for ``jupyter_server`` (via ``jupyter-events``'
``jsonschema[format-nongpl]``), and importing it compiles its Lark grammars: measured 2.0 of the 2.3 CPU-s
that ``import emgsim.config`` costs, paid again by each of a study's ~100 job processes (issue 17).
emgsim's schemas use no ``format`` keyword and validate without a format checker, so the checker is never
used. :func:`skip_unused_format_checkers` marks that module unavailable in the calling process only, which
is what jsonschema does when it is not installed (the ``iri`` formats are then not checked); Jupyter's own
processes are not affected. The same extra installs the checkers of the ``duration``, ``date-time``, ``uri``,
``color``, ``uri-template`` and ``hostname`` formats (``isoduration``, which imports ``arrow``,
``rfc3339_validator``, ``rfc3986_validator``, ``webcolors``, ``uri_template``, ``fqdn``), which only
``jsonschema._format`` imports: skipped too, 0.08 CPU-s of each process (eight alternating pairs).
``idna`` and ``jsonpointer``, which other libraries import, are left alone.

SciPy 1.17 rewrites the docstring of every function it marks with its array-API capabilities (the decorator
``scipy._lib._array_api.xp_capabilities``) when the module is imported: each docstring is parsed by numpydoc's
scraper and re-rendered with an "Array API Standard Support" note. ``import scipy.signal`` applies it to 657
functions; measured (eight alternating fresh processes, light load) 0.3 of the 1.3 CPU-s that importing
scipy.signal, stats, optimize and interpolate costs, in each job that filters or fits (docs/notes/speed.md).
:func:`skip_array_api_docstring_notes` makes that decorator return the function unchanged in the calling
process (SciPy's functions and their results are the same; only ``help()`` lacks the note), and does so
lazily, when SciPy itself first imports the module, so a process that never imports SciPy pays nothing.
:func:`start_process` is both calls, as every emgsim process (the Snakefile, each job, the CLI, the notebook
kernels) starts.

:func:`end_process` ends a job process after its step without the interpreter's teardown of the imported
modules (0.5-0.9 CPU-s a job). :func:`cancel_pending_timers` ends a Snakemake run without waiting for its
scheduler's re-evaluation timers (``max-jobs-per-timespan`` in ``profiles/default/config.yaml``): Python
waits for every pending ``threading.Timer`` before a process exits, up to one timespan (5 s) for nothing.
"""

from __future__ import annotations

import importlib.abc
import importlib.machinery
import importlib.util
import sys
import threading
from collections.abc import Callable, Sequence
from types import ModuleType
from typing import Any, NoReturn

#: Optional format checkers of jsonschema that emgsim never uses and that are slow to import.
UNUSED_FORMAT_CHECKERS: tuple[str, ...] = (
    "rfc3987_syntax",
    "isoduration",
    "rfc3339_validator",
    "rfc3986_validator",
    "webcolors",
    "uri_template",
    "fqdn",
)


def skip_unused_format_checkers() -> None:
    """Make ``import jsonschema`` skip :data:`UNUSED_FORMAT_CHECKERS` in this process.

    Call it before jsonschema is first imported (it has no effect after). A module already imported is
    left alone.
    """
    for name in UNUSED_FORMAT_CHECKERS:
        sys.modules.setdefault(name, None)  # type: ignore[assignment]


#: The SciPy module whose decorator rewrites docstrings at import (:func:`skip_array_api_docstring_notes`).
ARRAY_API_MODULE = "scipy._lib._array_api"


def _identity(function: Any) -> Any:
    return function


def _capabilities_without_docstring_note(**_capabilities: Any) -> Callable[[Any], Any]:
    """``xp_capabilities(...)`` that leaves the decorated function as it is (its docstring included)."""
    return _identity


def _skip_docstring_note(module: ModuleType) -> None:
    if callable(getattr(module, "xp_capabilities", None)):
        module.xp_capabilities = _capabilities_without_docstring_note  # type: ignore[attr-defined]


class _PatchOnImport(importlib.abc.MetaPathFinder):
    """Finds :data:`ARRAY_API_MODULE` with the other finders and patches it right after it executes."""

    def find_spec(
        self, fullname: str, path: Sequence[str] | None, target: ModuleType | None = None
    ) -> importlib.machinery.ModuleSpec | None:
        if fullname != ARRAY_API_MODULE:
            return None
        sys.meta_path.remove(self)  # once: the other finders locate the module
        spec = importlib.util.find_spec(fullname)
        loader = spec.loader if spec is not None else None
        if loader is None or not hasattr(loader, "exec_module"):
            return spec
        execute = loader.exec_module

        def exec_module(module: ModuleType) -> None:
            execute(module)
            _skip_docstring_note(module)

        loader.exec_module = exec_module  # type: ignore[method-assign]  # this module's loader only
        return spec


def skip_array_api_docstring_notes() -> None:
    """Make SciPy's array-API capability decorator leave docstrings alone in this process (module docstring).

    Call it before SciPy is first imported; if the module is already imported it is patched at once (the
    functions decorated before keep their rewritten docstrings). Calling it twice installs one hook.
    """
    module = sys.modules.get(ARRAY_API_MODULE)
    if module is not None:
        _skip_docstring_note(module)
    elif not any(isinstance(finder, _PatchOnImport) for finder in sys.meta_path):
        sys.meta_path.insert(0, _PatchOnImport())


def start_process() -> None:
    """What every emgsim process does first: :func:`skip_unused_format_checkers` and
    :func:`skip_array_api_docstring_notes` (before jsonschema and SciPy are imported)."""
    skip_unused_format_checkers()
    skip_array_api_docstring_notes()


def end_process() -> NoReturn:
    """End a process whose work is done without the interpreter's teardown: exit code 0.

    Runs the ``atexit`` handlers (emgsim's own clean-ups, ``weakref.finalize`` objects, logging's flush),
    flushes stdout and stderr, and leaves with ``os._exit``. What that skips is the finalisation of the
    modules a job imported (pandas, SciPy, matplotlib, CasADi, Pinocchio), which frees memory and nothing
    else: measured in fresh processes, 0.5-0.9 CPU-s after a job's step against 0.03 with this, in each of
    a study's ~43 jobs. For ``workflow/scripts/run.py`` after a job's step has returned: every file a step
    writes is closed by then (the writers use ``with``; ``emgsim.datafiles.atomic_path`` renames a closed
    file). A failed job (``SystemExit`` with its code) exits normally.
    """
    import atexit
    import os

    atexit._run_exitfuncs()
    for stream in (sys.stdout, sys.stderr, sys.__stdout__, sys.__stderr__):
        try:
            if stream is not None:
                stream.flush()
        except (OSError, ValueError):
            pass  # a closed or broken stream: nothing left to flush
    os._exit(0)


def cancel_pending_timers() -> int:
    """Cancel every pending ``threading.Timer`` of this process; returns how many were cancelled.

    For the Snakefile's ``onsuccess``/``onerror`` handlers: Snakemake's job scheduler leaves timers that would
    only re-evaluate a schedule that has ended, and a non-daemon timer keeps the process alive until it fires.
    """
    timers = [t for t in threading.enumerate() if isinstance(t, threading.Timer) and t.is_alive()]
    for timer in timers:
        timer.cancel()
    return len(timers)
