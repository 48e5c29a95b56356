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
    description: >
      Age in whole years at the time of recording (paper §2.2 - 22 +/- 1 years); leave empty when unknown.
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
      delimited (no header line; give delimiter and columns), c3d (analog channels, read with ezc3d), mat
      (MATLAB MAT-file v4-v7, read with scipy.io.loadmat; channels name top-level variables or struct.field
      paths holding 1-D numeric vectors; v7.3/HDF5 files are not supported).
    enum: ["csv", "tsv", "delimited", "c3d", "mat"]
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
  channel_rates:
    type: string
    description: >
      ';'-separated channel=rate pairs (rate in Hz) for channels logged slower than sampling_rate_hz beside the
      EMG, e.g. Goniometer=50;Aux=200 - in a text table such a column holds values only in its first rows and
      is empty after them; in a mat file its vector is shorter. The reader checks the count against the rate
      (+/- 1 sample), puts the angle on the EMG clock (cubic spline) and trims EMG samples after the last slow
      sample (counted in report.json). rate auto infers sampling_rate_hz * n_values / n_rows, rounded to a
      whole Hz (an explicit opt-in; the inferred rate is recorded). Channels not listed are at
      sampling_rate_hz; EMG channels must be. Not supported for c3d.
    pattern: "^[^;=]+=[^;=]+(;[^;=]+=[^;=]+)*$"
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
    description: >
      Unit of the angle channel - deg (degrees), rad (radians) or raw (e.g. ADC counts or volts; needs
      angle_calibration); converted to degrees on reading.
    enum: ["deg", "rad", "raw"]
    default: "deg"
  angle_calibration:
    type: string
    description: >
      Only for angle_unit raw - the linear conversion to degrees, either scale=<s>,offset_deg=<o>
      (deg = s * value + o) or two points <value1>=<deg1>,<value2>=<deg2> (raw values read at two known
      angles, e.g. 2048=0,3186=100). angle_sign is applied after it.
    pattern: "^[^,=]+=[^,=]+,[^,=]+=[^,=]+$"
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
  start_angle_deg:
    type: number
    description: >
      Only for a participant without a goniometer (empty angle_channel) - the elbow flexion angle in degrees
      a simulation starts from (0 = full extension; -30 to 180, the anatomical range).
    minimum: -30
    maximum: 180
  hand_load_kg:
    type: number
    description: Mass held in the hand during the trials in kg (0 - no load; at most 50).
    minimum: 0
    maximum: 50
    default: 0
  hand_load_distance_m:
    type: number
    description: >
      Distance in metres of the hand load's centre from the elbow joint along the forearm (> 0, at most 1);
      required when hand_load_kg > 0 and an error without a load.
    exclusiveMinimum: 0
    maximum: 1
  humerus_scale:
    type: number
    description: >
      Uniform scale factor of the model's humerus for this participant (0.5 to 2, default 1), as OpenSim's
      ScaleTool (e.g. measured over model acromion-to-elbow length).
    minimum: 0.5
    maximum: 2
    default: 1
  forearm_scale:
    type: number
    description: >
      Uniform scale factor of the model's forearm + hand (0.5 to 2, default 1), as OpenSim's ScaleTool (e.g.
      measured over model elbow-to-wrist length); the mass scales with the volume unless forearm_mass_kg is given.
    minimum: 0.5
    maximum: 2
    default: 1
  forearm_mass_kg:
    type: number
    description: >
      This participant's forearm + hand mass in kg (> 0, at most 10; e.g. from body mass and anthropometric
      tables); empty - the model's mass scaled with forearm_scale cubed.
    exclusiveMinimum: 0
    maximum: 10

required:
  - participant_id
  - sex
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
          enum: ["csv", "tsv", "c3d", "mat"]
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
  - description: channel_rates is not supported for format c3d (the analog channels of a C3D file share one ANALOG:RATE)
    if:
      properties:
        format:
          const: c3d
      required: [format]
    then:
      not:
        required: [channel_rates]
  - description: angle_unit raw needs angle_calibration (how the raw values map to degrees)
    if:
      properties:
        angle_unit:
          const: raw
      required: [angle_unit]
    then:
      required: [angle_calibration]
  - description: angle_calibration is only for angle_unit raw (deg and rad are converted without it)
    if:
      required: [angle_calibration]
    then:
      properties:
        angle_unit:
          const: raw
      required: [angle_unit]
  - description: angle_calibration needs angle_channel (the channel it converts)
    if:
      required: [angle_calibration]
    then:
      required: [angle_channel]
  - description: start_angle_deg is only for a participant without a goniometer; leave it empty when angle_channel is given
    if:
      required: [angle_channel]
    then:
      not:
        required: [start_angle_deg]
  - description: hand_load_kg > 0 needs hand_load_distance_m (the load's distance from the elbow)
    if:
      properties:
        hand_load_kg:
          exclusiveMinimum: 0
      required: [hand_load_kg]
    then:
      required: [hand_load_distance_m]
  - description: hand_load_distance_m is only for a hand load; give hand_load_kg > 0 or leave hand_load_distance_m empty
    if:
      required: [hand_load_distance_m]
    then:
      properties:
        hand_load_kg:
          exclusiveMinimum: 0
      required: [hand_load_kg]
