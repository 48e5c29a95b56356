"""The kernel of emgsim's headless notebook runs (:func:`emgsim.report.notebooks.kernel_spec`): ipykernel's
own launcher, started as emgsim's other processes start.

``python -m emgsim.report.kernel -f <connection file>`` does what ``python -m ipykernel_launcher`` does (drop
the working folder from ``sys.path`` while ipykernel is imported; IPython adds it back), after
:func:`emgsim.startup.start_process`: a notebook whose cells import ``jsonschema`` (through emgsim's config
validation) then no longer compiles ``rfc3987_syntax``'s grammars, 1.3 CPU-s a kernel (issue 17), and SciPy's
array-API decorator leaves docstrings alone. The cells, their outputs and the executed copies are the same.
"""

from __future__ import annotations

import sys
from pathlib import Path


def main() -> None:
    """Start an ipykernel kernel (its command line is ipykernel's: ``-f <connection file>``)."""
    if sys.path and (sys.path[0] == "" or Path(sys.path[0]) == Path.cwd()):
        del sys.path[0]
    from emgsim.startup import start_process

    start_process()
    from ipykernel import kernelapp

    kernelapp.launch_new_instance()


if __name__ == "__main__":
    main()
