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

import logging
import sys
from collections.abc import Callable, Mapping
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


def run_step(step: RuleStep, smk: Any) -> None:
    """Run a rule's step on the Snakemake job ``smk`` with the job's log file as stderr.

    A user's mistake (an :class:`~emgsim.errors.EmgsimError`: bad input file, bad config value) is printed as
    one clear line and the job fails with exit code 1; anything else is a bug and keeps its traceback.
    """
    if smk is None:
        raise SystemExit("this script is run by Snakemake (snakemake --cores 2)")
    log_path = smk.log[0] if len(smk.log) else None
    stream = open(log_path, "w") if log_path else sys.stderr  # noqa: SIM115
    logging.basicConfig(
        stream=stream, level=logging.INFO, format="%(levelname)s %(name)s: %(message)s", force=True
    )
    sys.stderr = stream
    try:
        step(
            inputs=smk.input,
            outputs=smk.output,
            params=smk.params,
            wildcards=smk.wildcards,
            config=smk.config,
        )
    except EmgsimError as err:
        print(f"error: {err}", file=stream)
        stream.flush()
        if stream is not sys.__stderr__:
            print(f"error in rule {smk.rule}: {err}", file=sys.__stderr__)
        raise SystemExit(1) from None
    finally:
        stream.flush()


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
