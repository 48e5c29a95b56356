"""Which step runs which rule: the dispatch of the one entry script ``workflow/scripts/run.py``."""

from __future__ import annotations

from emgsim.pipeline import notebooks, outcomes, paper, preprocess, provenance, screening, simulate
from emgsim.pipeline.runner import RuleStep

#: Rule name -> step (:class:`emgsim.pipeline.runner.RuleStep`).
STEPS: dict[str, RuleStep] = {
    "preprocess": preprocess.preprocess,
    "select_cycles": screening.select_cycles,
    "screening": screening.screening,
    "outcomes": outcomes.outcomes,
    "paper_tables": paper.paper_tables,
    "paper_audit": paper.paper_audit,
    "paper_comparison": paper.paper_comparison,
    "paper_figures": paper.paper_figures,
    "notebooks": notebooks.notebooks,
    "provenance": provenance.provenance,
}
#: The rules ``simulate_<family>`` (one per job family of config/scenarios.yaml, workflow/rules/simulate.smk)
#: all run :func:`emgsim.pipeline.simulate.simulate_family`.
FAMILY_RULE_PREFIX = "simulate_"


def step_for_rule(rule: str) -> RuleStep:
    """The step of a rule (see :data:`STEPS` and :data:`FAMILY_RULE_PREFIX`).

    Raises:
        LookupError: no step for this rule (a rule added to the workflow without its step: a bug).
    """
    if rule in STEPS:
        return STEPS[rule]
    if rule.startswith(FAMILY_RULE_PREFIX):
        return simulate.simulate_family
    raise LookupError(f"no step for rule {rule!r} in emgsim.pipeline.rules")
