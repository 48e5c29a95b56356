# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P04
mapping:
  gains:
    BIClong: 0.07123067810498018
    TRIlong: 0.10323938134915184
    BRA: 0.07123067810498018
    BRD: 0.07123067810498018
  shape_a: -2.2490931770337417
  delay_s: 0.055
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.6232885451850618
  TRIlong: 0.8724293046089344
  BRA: 0.42663175152055377
  BRD: 0.38083027933017943
normalised_gains:
  BIClong: 0.044397265728598534
  TRIlong: 0.09006906167869713
  BRA: 0.030389268961924454
  BRD: 0.0271267990395977
peak_drive:
  flexors: 0.6232885451850618
  triceps: 0.8724293046089344
rest:
  angle_deg: 14.97109263404015
  excitation:
    BIClong: 0.01
    TRIlong: 0.03704084028907664
    BRA: 0.01
    BRD: 0.01
movement:
  cycle_duration_s: 2.6675713802313004
  peak_angle_deg: 78.95355065907236
emg_gain_mv:
  BIClong: 1.201044792903868
  TRIlong: 0.7628903445697022
  BRA: 0.5930064936687443
  BRD: 0.7847675337800457
