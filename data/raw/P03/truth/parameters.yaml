# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P03
mapping:
  gains:
    BIClong: 0.08678998138927843
    TRIlong: 0.18195262261509515
    BRA: 0.08678998138927843
    BRD: 0.08678998138927843
  shape_a: -1.1821591876433444
  delay_s: 0.05
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.7434418094230049
  TRIlong: 0.7127896256133259
  BRA: 0.5455342096690989
  BRD: 0.4789124512063064
normalised_gains:
  BIClong: 0.06452330080383407
  TRIlong: 0.12969394175317644
  BRA: 0.04734690390439581
  BRD: 0.041564802727289046
peak_drive:
  flexors: 0.7434418094230053
  triceps: 0.7127896256133259
rest:
  angle_deg: 16.915817596938396
  excitation:
    BIClong: 0.01
    TRIlong: 0.024744270990946192
    BRA: 0.01
    BRD: 0.01
movement:
  cycle_duration_s: 2.4251167962029228
  peak_angle_deg: 84.07354278042197
emg_gain_mv:
  BIClong: 0.8953318772368595
  TRIlong: 1.0607274424703472
  BRA: 0.5756702896907993
  BRD: 0.9368800194391348
