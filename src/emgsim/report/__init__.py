"""Stage 4, what readers see: the paper's figures and tables regenerated beside its values, the Table 4 audit,
the claim-by-claim comparison, screening outputs, the provenance manifest and the executed notebooks.

May import ``emgsim.study``, ``emgsim.emg``, ``emgsim.biomech``, ``emgsim.reference`` and the foundation
modules; never ``emgsim.pipeline``.
"""
