# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P05
mapping:
  gains:
    BIClong: 0.060329671717942776
    TRIlong: 0.1968635956176077
    BRA: 0.060329671717942776
    BRD: 0.060329671717942776
  shape_a: -1.9111429482382252
  delay_s: 0.04
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.8274188025007627
  TRIlong: 0.5102726565252548
  BRA: 0.567752051483344
  BRD: 0.5075109210494189
normalised_gains:
  BIClong: 0.049917904728124345
  TRIlong: 0.10045410990891018
  BRA: 0.034252294883178686
  BRD: 0.030617967260182215
peak_drive:
  flexors: 0.8274188025007627
  triceps: 0.5102726565252548
rest:
  angle_deg: 17.746432133166863
  excitation:
    BIClong: 0.01
    TRIlong: 0.03161858003586971
    BRA: 0.01
    BRD: 0.01
movement:
  cycle_duration_s: 2.95039872560875
  peak_angle_deg: 81.3698649219977
emg_gain_mv:
  BIClong: 0.8110076754863381
  TRIlong: 0.6829182521156077
  BRA: 0.24846936013341953
  BRD: 0.8321899669067524
