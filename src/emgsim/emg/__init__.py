"""Stage 1, EMG (paper §2.2): the participants sheet, raw-trial readers and gap handling, preprocessing
(band-pass, envelope, normalisation, cycle segmentation) and the signal-quality metrics screening uses.

Owns everything that touches raw recordings. May import only the package root and its foundation modules
(``emgsim.errors``, ``emgsim.datafiles``, ``emgsim.config``, ``emgsim.resources``).
"""
