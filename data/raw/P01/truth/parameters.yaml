# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P01
mapping:
  gains:
    BIClong: 0.08977046184965107
    TRIlong: 0.16028294300013912
    BRA: 0.08977046184965107
    BRD: 0.08977046184965107
  shape_a: -1.5723882476870206
  delay_s: 0.025
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.6246152102098024
  TRIlong: 0.7034064338978697
  BRA: 0.45869368649342923
  BRD: 0.3993953871714367
normalised_gains:
  BIClong: 0.05607199589885085
  TRIlong: 0.11274405335038339
  BRA: 0.041177144084034195
  BRD: 0.03585390836700007
peak_drive:
  flexors: 0.6246152102098024
  triceps: 0.7034064338978697
rest:
  angle_deg: 16.30193746503815
  excitation:
    BIClong: 0.01
    TRIlong: 0.025930824350665866
    BRA: 0.01
    BRD: 0.01
movement:
  cycle_duration_s: 2.5138382952766705
  peak_angle_deg: 85.49984973611454
emg_gain_mv:
  BIClong: 0.9683270029819365
  TRIlong: 1.2422940344840228
  BRA: 0.7406822336030108
  BRD: 1.0843391694644986
