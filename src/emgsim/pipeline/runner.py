"""Glue for the Snakemake scripts: log redirection and user-facing errors without tracebacks."""

from __future__ import annotations

import logging
import sys
from collections.abc import Callable
from typing import Any

from emgsim.errors import EmgsimError


def run_step(main: Callable[[Any], None], smk: Any) -> None:
    """Run a rule's ``main(snakemake)`` with its log file as stderr.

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
        main(smk)
    except EmgsimError as err:
        print(f"error: {err}", file=stream)
        stream.flush()
        if stream is not sys.__stderr__:
            print(f"error in rule {smk.rule}: {err}", file=sys.__stderr__)
        raise SystemExit(1) from None
    finally:
        stream.flush()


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
