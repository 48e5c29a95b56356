"""emgsim: EMG-driven musculoskeletal simulation of upper-limb impairment scenarios.

The package holds all domain logic of the study pipeline; the Snakemake workflow in ``workflow/`` only
wires its functions together. See README.md for the study, the commands and the outputs.
"""

__version__ = "0.1.0"

#: The four elbow muscles of the model (OpenSim Arm26 / MoBL-ARMS names), paper §2.3.
MUSCLES: tuple[str, ...] = ("BIClong", "TRIlong", "BRA", "BRD")
#: Elbow flexors (agonists of flexion), paper §2.4.1.
FLEXORS: tuple[str, ...] = ("BIClong", "BRA", "BRD")
#: Elbow extensor (antagonist of flexion), paper §2.4.2.
EXTENSORS: tuple[str, ...] = ("TRIlong",)
