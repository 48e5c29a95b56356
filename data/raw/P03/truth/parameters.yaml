# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P03
mapping:
  gains:
    BIClong: 0.08759839405339159
    TRIlong: 0.1819526264401369
    BRA: 0.08759839405339159
    BRD: 0.08759839405339159
  shape_a: -1.1821591876433444
  delay_s: 0.05
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.7434418094230053
  TRIlong: 0.7127896256133259
  BRA: 0.5196734457711659
  BRD: 0.45824384971714527
normalised_gains:
  BIClong: 0.06512430857760287
  TRIlong: 0.12969394447962654
  BRA: 0.04552255928174642
  BRD: 0.04014142532006565
peak_drive:
  flexors: 0.7434418094230053
  triceps: 0.7127896256133259
rest:
  angle_deg: 16.915817596941956
  excitation:
    BIClong: 0.01
    TRIlong: 0.03324995637075803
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
