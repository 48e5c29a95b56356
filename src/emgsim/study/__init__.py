"""Stage 3, the study design and its measures: virtual-impairment scenarios (§2.4), dataset screening and the
representative (§3.1), outcome measures (§2.5, §2.8) and the Movement Quality Index (§2.7).

May import ``emgsim.emg``, ``emgsim.biomech``, ``emgsim.reference`` and the foundation modules; never
``emgsim.report`` or ``emgsim.pipeline``.
"""
