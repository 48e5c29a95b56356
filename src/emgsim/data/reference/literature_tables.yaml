# Tables 1 and 2 of: Cicėnas D., Daunoravičienė K. EMG-Driven Musculoskeletal Modelling Framework for Virtual
# Simulation of Upper Limb Activation-Modulated Impairment Scenarios. Medicina 2026, 62(3):530.
# doi:10.3390/medicina62030530. Licensed CC BY 4.0 (https://creativecommons.org/licenses/by/4.0/).
#
# These two tables are literature summaries (paper §1), not results of the study; they are kept here so that
# every table of the paper can be rendered into results/tables/.
#
# Transcription note: the text capture of the paper (shared/paper/cicenas2026_medicina.txt, lines 329-342)
# holds the table bodies, but with the cell boundaries lost (cells run together without separators). The
# cell text below is copied verbatim; the split into columns is ours, made at the evident boundaries
# (capitalised start of the next column's phrase). One split is uncertain and marked `split_uncertain`.
# Bracketed numbers are the paper's reference numbers; their entries are under `references`.

tables:
  table1:
    number: 1
    caption: "Comparison of common clinical assessment tools and EMG-driven modelling."
    source_lines: "329-335"
    columns:
      - Method
      - Clinical Use
      - Measurement
      - Limitations
      - Ability to Reflect Functional Muscle Contribution
    rows:
      - - "Goniometry/ROM measurement"
        - "Joint range of motion assessment"
        - "Static or active joint angles"
        - "Measures only joint excursion. No data on muscle activation, timing, coordination or load. Inter/Intratester variability, landmarking errors [1,2]."
        - "No insight into which muscles or how they generate movement."
      - - "Dynamometry"
        - "Strength testing (isometric force)"
        - "Maximal (or sub-maximal) voluntary contraction force"
        - "Isolated strength, not task-specific, no information on muscle coordination, or functional movement dynamics [3]."
        - "Low—only maximal capacity, not real-life function."
      - - "Surface EMG"
        - "Muscle activation during tasks, neuromuscular assessment"
        - "EMG amplitude, onset/offset, timing"
        - "Technical issues (crosstalk, variability, dependency on electrode placement), lack of standardized interpretation, limited biomechanical context. Clinical adoption low despite extensive research [4,5]. These limitations highlight the need for modelling-based approaches that explicitly integrate EMG with musculoskeletal mechanics, rather than relying on signal-level interpretation alone."
        - "Medium—shows activation but without force, moment or joint kinematics, so limited functional insight."
      - - "EMG-driven musculoskeletal modelling (this study)"
        - "Integrative simulation of muscle activation-force-joint kinetics/kinematics"
        - "Processed EMG muscle activations, muscle forces, joint moments and kinematics-movement trajectories"
        - "Requires signal processing pipeline, expertise, computational modelling, not yet standard clinical tool"
        - "Potentially provides quantitative, functional, subject-specific insight into how muscles contribute to movement."
    split_uncertain:
      - row: 4
        note: >-
          The capture reads "...joint moments and kinematics-movement trajectoriesRequires signal processing...";
          "kinematics-movement trajectories" is kept as one Measurement cell as printed in the capture.
  table2:
    number: 2
    caption: "Barriers limiting clinical use of EMG."
    source_lines: "336-342"
    columns:
      - Barrier Category
      - Description
    rows:
      - - "Educational"
        - "Limited formal training in signal processing and EMG interpretation; lack of standardized educational frameworks; communication gap between engineers and clinicians [4]."
      - - "Technical/Methodological"
        - "Signal susceptibility to crosstalk, electrode placement variability, skin–electrode interface effects, normalization inconsistencies, and inter-session variability [5,7]."
      - - "Interpretational limitations"
        - "EMG amplitude does not directly reflect muscle force, joint moments, or mechanical output without biomechanical modelling context [5]."
      - - "Limited availability of clinically validated integrative tools"
        - "Absence of standardized, clinically adopted frameworks that combine EMG with quantitative biomechanical modelling for routine functional assessment [4,5]."

# The paper's reference list entries cited in Tables 1-2 (verbatim from the capture, lines 268-274).
references:
  1: "Nussbaumer, S.; Leunig, M.; Glatthorn, J.F.; Stauffacher, S.; Gerber, H.; Maffiuletti, N. Validity and test-retest reliability of manual goniometers for measuring passive hip range of motion in femoroacetabular impingement patients. BMC Musculoskelet. Disord. 2010, 11, 194."
  2: "Fieseler, G.; Laudner, K.G.; Irlenbusch, L.; Meyer, H.; Schulze, S.; Delank, K.S.; Hermasi, S.; Bartels, T.; Schwesig, R. Inter- and intrarater reliability of goniometry and hand held dynamometry for patients with subacromial impingement syndrome. J. Exerc. Rehabil. 2017, 13, 704–710."
  3: "Fieseler, G.; Molitor, T.; Irlenbusch, L.; Delank, K.S.; Laudner, K.G.; Hermassi, S.; Schwesig, R. Intrarater reliability of goniometry and hand-held dynamometry for shoulder and elbow examinations in female team handball athletes and asymptomatic volunteers. Arch. Orthop. Trauma Surg. 2015, 135, 1719–1726."
  4: "Campanini, I.; Disselhorst-Klug, C.; Rymer, W.Z.; Merletti, R. Surface EMG in Clinical Assessment and Neurorehabilitation: Barriers Limiting Its Use. Front. Neurol. 2020, 11, 934."
  5: "Cappellini, G.; Sylos-labini, F.; Assenza, C.; Libernini, L.; Morelli, D.; Lacquanini, F.; Ivanenko, Y. Clinical Relevance of State-of-the-Art Analysis of Surface Electromyography in Cerebral Palsy. Front. Neurol. 2020, 11, 583296."
  7: "Merletti, R.; Campanini, I.; Rymer, W.Z.; Disselhorst-Klug, C. Editorial: Surface Electromyography: Barriers Limiting Widespread Use of sEMG in Clinical Assessment and Neurorehabilitation. Front. Neurol. 2021, 12, 10–13."
