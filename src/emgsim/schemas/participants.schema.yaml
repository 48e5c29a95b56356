$schema: "https://json-schema.org/draft/2020-12/schema"
description: >
  One row of config/participants.tsv (one participant; paper §2.2: five participants, surface EMG at 2000 Hz,
  cyclic elbow flexion-extension). Contract: docs/DESIGN.md. Cells are read as text; emgsim.emg.io converts the
  integer/number columns below to numbers and leaves empty cells out before validating, so an empty optional
  cell takes the default given here. Use emgsim.emg.sheet.load_participants (or validate
  emgsim.emg.sheet.typed_participants(sheet) with snakemake's validate) rather than the raw text table.
type: object

properties:
  participant_id:
    type: string
    description: Participant identifier, used as the {participant} wildcard and in every output path.
    pattern: "^[A-Za-z0-9_-]+$"
  sex:
    type: string
    description: Sex of the participant (M male, F female, X other, NA not available); paper §2.2 reports 3 M, 2 F.
    enum: ["M", "F", "X", "NA"]
  age_years:
    type: integer
    description: Age in whole years at the time of recording (paper §2.2 - 22 +/- 1 years).
    minimum: 0
    maximum: 130
  trials:
    type: string
    description: >
      ';'-separated raw trial files of this participant, paths relative to the repository root
      (e.g. data/raw/P01/trial01.csv;data/raw/P01/trial02.csv). The file stem is the trial label and must be
      unique within the participant.
    pattern: "^[^;]+(;[^;]+)*$"
  format:
    type: string
    description: >
      File format of every trial of this participant - csv (header line, comma), tsv (header line, tab),
      delimited (no header line; give delimiter and columns), c3d (analog channels, read with ezc3d).
    enum: ["csv", "tsv", "delimited", "c3d"]
  delimiter:
    type: string
    description: >
      Only for format delimited - the field delimiter (';', ',', 'tab' for a tab, 'space' for a single space).
      Leave empty for the other formats.
    enum: [";", ",", "tab", "space"]
  columns:
    type: string
    description: >
      Only for format delimited - ','-separated names of all columns in file order (e.g. time,EMG1,EMG2,ANG);
      the channels and angle_channel refer to these names. Leave empty for the other formats.
    pattern: "^[^,]+(,[^,]+)*$"
  sampling_rate_hz:
    type: number
    description: >
      Sampling rate of the recording in Hz (paper §2.2 - Delsys Trigno at 2000 Hz). For c3d it must agree with
      the file's ANALOG:RATE. Whether it is high enough for the 20-450 Hz band-pass is checked by preprocessing.
    exclusiveMinimum: 0
    maximum: 1000000
  channels:
    type: string
    description: >
      ';'-separated MUSCLE=channel pairs mapping model muscles (BIClong, TRIlong, BRA, BRD; paper §2.3) to
      file channels, e.g. BIClong=EMG1;TRIlong=EMG2. Muscles not listed were not recorded and are driven with
      zero activation (paper §2.1).
    pattern: "^[^;=]+=[^;=]+(;[^;=]+=[^;=]+)*$"
  emg_scale_to_mv:
    type: number
    description: Factor that converts the raw EMG values to millivolts (e.g. ADC counts to mV); 1 if already mV.
    exclusiveMinimum: 0
    default: 1
  angle_channel:
    type: string
    description: >
      Channel of the elbow goniometer angle; leave empty when no angle was recorded (then segmentation must be
      emg).
    minLength: 1
  angle_unit:
    type: string
    description: Unit of the angle channel - deg (degrees) or rad (radians); converted to degrees on reading.
    enum: ["deg", "rad"]
    default: "deg"
  angle_sign:
    type: integer
    description: >
      1 or -1 - the recorded angle is multiplied by this so that elbow flexion is positive and 0 deg is full
      extension (OpenSim Arm26 r_elbow_flex convention, docs/DESIGN.md).
    enum: [1, -1]
    default: 1
  segmentation:
    type: string
    description: >
      How movement cycles are segmented (paper §2.2) - angle (from the goniometer; needs angle_channel) or emg
      (from flexor bursts, for participants without an angle channel).
    enum: ["angle", "emg"]
    default: "angle"

required:
  - participant_id
  - sex
  - age_years
  - trials
  - format
  - sampling_rate_hz
  - channels

additionalProperties: false

allOf:
  - description: format delimited needs both delimiter and columns
    if:
      properties:
        format:
          const: delimited
      required: [format]
    then:
      required: [delimiter, columns]
  - description: delimiter and columns must be empty unless format is delimited
    if:
      properties:
        format:
          enum: ["csv", "tsv", "c3d"]
      required: [format]
    then:
      not:
        anyOf:
          - required: [delimiter]
          - required: [columns]
  - description: segmentation angle (the default) needs angle_channel
    if:
      properties:
        segmentation:
          const: angle
    then:
      required: [angle_channel]
