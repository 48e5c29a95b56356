# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P05
mapping:
  gains:
    BIClong: 0.05986120226082234
    TRIlong: 0.1968635906293525
    BRA: 0.05986120226082234
    BRD: 0.05986120226082234
  shape_a: -1.9111429482382252
  delay_s: 0.04
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.8274188025007627
  TRIlong: 0.5102726565252548
  BRA: 0.5964012374672768
  BRD: 0.5313064693390864
normalised_gains:
  BIClong: 0.04953028429090557
  TRIlong: 0.10045410736353995
  BRA: 0.03570129510463339
  BRD: 0.031804644023590456
peak_drive:
  flexors: 0.8274188025007627
  triceps: 0.5102726565252548
rest:
  angle_deg: 17.746432133165175
  excitation:
    BIClong: 0.01
    TRIlong: 0.02313499648571462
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
