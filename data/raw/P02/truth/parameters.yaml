# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P02
mapping:
  gains:
    BIClong: 0.08720722209009782
    TRIlong: 0.12384697745829941
    BRA: 0.08720722209009782
    BRD: 0.08720722209009782
  shape_a: -2.0938136325240193
  delay_s: 0.035
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.5457653350395406
  TRIlong: 0.764077164460361
  BRA: 0.382492861310156
  BRD: 0.33188000852988914
normalised_gains:
  BIClong: 0.04759467878186986
  TRIlong: 0.09462864736332366
  BRA: 0.03335613990415175
  BRD: 0.0289423336111296
peak_drive:
  flexors: 0.5457653350395406
  triceps: 0.764077164460361
rest:
  angle_deg: 20.340824604527192
  excitation:
    BIClong: 0.01
    TRIlong: 0.026339268067064277
    BRA: 0.01
    BRD: 0.01
movement:
  cycle_duration_s: 2.910222013683366
  peak_angle_deg: 83.98931847064215
emg_gain_mv:
  BIClong: 0.9204699536979312
  TRIlong: 1.0090702490972736
  BRA: 0.5787582640693435
  BRD: 0.47158185776600803
