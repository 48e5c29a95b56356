# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P01
mapping:
  gains:
    BIClong: 0.09063436488634079
    TRIlong: 0.16028294628723808
    BRA: 0.09063436488634079
    BRD: 0.09063436488634079
  shape_a: -1.5723882476870206
  delay_s: 0.025
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.6246152102098024
  TRIlong: 0.7034064338978697
  BRA: 0.43696744009178573
  BRD: 0.3828249426774083
normalised_gains:
  BIClong: 0.05661160287571368
  TRIlong: 0.11274405566254993
  BRA: 0.03960426640872917
  BRD: 0.03469709554221672
peak_drive:
  flexors: 0.6246152102098024
  triceps: 0.7034064338978697
rest:
  angle_deg: 16.301937465034857
  excitation:
    BIClong: 0.01
    TRIlong: 0.034446879969376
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
