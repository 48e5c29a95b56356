"""Which step runs which rule: the dispatch of the one entry script ``workflow/scripts/run.py``.

Steps are named as ``module:function`` and imported on lookup, so a job imports only its own stage (the
cohort-wide screening jobs, for instance, never import the raw-data readers and their schema validation).
"""

from __future__ import annotations

from importlib import import_module

from emgsim.pipeline.runner import RuleStep

#: Rule name -> its step (:class:`emgsim.pipeline.runner.RuleStep`) as ``module:function``.
STEPS: dict[str, str] = {
    "preprocess": "emgsim.pipeline.preprocess:preprocess",
    "select_cycle": "emgsim.pipeline.screening:select_cycle",
    "screening": "emgsim.pipeline.screening:screening",
    "calibrate": "emgsim.pipeline.calibrate:calibrate",
    "outcomes": "emgsim.pipeline.outcomes:outcomes",
    "paper_tables": "emgsim.pipeline.paper:paper_tables",
    "paper_audit": "emgsim.pipeline.paper:paper_audit",
    "paper_comparison": "emgsim.pipeline.paper:paper_comparison",
    "paper_figures": "emgsim.pipeline.paper:paper_figures",
    "simulate": "emgsim.pipeline.simulate:simulate",
    "opensim_model": "emgsim.pipeline.opensim:opensim_model",
    "opensim_index": "emgsim.pipeline.opensim:opensim_index",
    "notebooks": "emgsim.pipeline.notebooks:notebooks",
    "provenance": "emgsim.pipeline.provenance:provenance",
}


def step_for_rule(rule: str) -> RuleStep:
    """The step of a rule (see :data:`STEPS`), its module imported now.

    Raises:
        LookupError: no step for this rule (a rule added to the workflow without its step: a bug).
    """
    target = STEPS.get(rule)
    if target is None:
        raise LookupError(f"no step for rule {rule!r} in emgsim.pipeline.rules")
    module, _, name = target.partition(":")
    return getattr(import_module(module), name)
