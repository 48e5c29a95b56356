"""The synthetic cohort that stands in for the paper's non-public recordings, and its checks against the
hidden
ground truth (tests and ``make validate`` only; the study never reads the truth).

May import ``emgsim.emg``, ``emgsim.biomech``, ``emgsim.study`` and the foundation modules.
"""
