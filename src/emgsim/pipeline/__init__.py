"""The workflow's steps, one module per stage, each with the typed step function (plain paths and the config,
testable without Snakemake) and the rule function Snakemake calls through ``workflow/scripts/run.py``:

- :mod:`~emgsim.pipeline.preprocess`: rule ``preprocess`` (the only reader of raw data; also writes the
  participant's ``screening_metrics.tsv``);
- :mod:`~emgsim.pipeline.screening`: rules ``select_cycle`` (per participant) and ``screening``;
- :mod:`~emgsim.pipeline.simulate`: rule ``simulate``;
- :mod:`~emgsim.pipeline.outcomes`: rule ``outcomes``;
- :mod:`~emgsim.pipeline.paper`: rules ``paper_tables``, ``paper_audit``, ``paper_comparison``,
  ``paper_figures``;
- :mod:`~emgsim.pipeline.notebooks`, :mod:`~emgsim.pipeline.provenance`: rules ``notebooks``, ``provenance``;
- :mod:`~emgsim.pipeline.rules` maps rule names to steps, :mod:`~emgsim.pipeline.runner` runs them (the
  calling convention, the log, user errors), :mod:`~emgsim.pipeline.common` holds what stages share.

The top of the data flow: may import every stage; nothing in the package imports it (only the workflow and
the ``emgsim`` command do).
"""
