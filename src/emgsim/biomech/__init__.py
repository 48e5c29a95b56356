"""Stage 2, biomechanics (paper §2.3, §2.6): the elbow model (Pinocchio skeleton, muscle paths), the Hill
muscles, EMG-driven forward dynamics (CasADi/CVODES), OpenSim ``.sto``/``.osim`` files and the OpenSim
reference.

Owns the physics. May import only the package root and its foundation modules (``emgsim.errors``,
``emgsim.datafiles``, ``emgsim.config``, ``emgsim.resources``); ``opensim_reference`` imports nothing of
emgsim that imports CasADi (OpenSim bundles its own).
"""
