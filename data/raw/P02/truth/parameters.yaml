# Hidden true values of this digital-twin participant (emgsim.synth.twin); the pipeline never reads them.
participant_id: P02
mapping:
  gains:
    BIClong: 0.08636821618231073
    TRIlong: 0.12384697465092775
    BRA: 0.08636821618231073
    BRD: 0.08636821618231073
  shape_a: -2.0938136325240193
  delay_s: 0.035
note: u = f_A(g e(t - d)) with e the drive (fraction of maximal drive). The pipeline normalises each envelope to
  its maximum across trials, e_norm ~ drive / drive_max, so the gains it can recover are normalised_gains = g *
  drive_max; sum over flexors of g * drive is normalisation-invariant.
drive_max:
  BIClong: 0.5457653350395406
  TRIlong: 0.764077164460361
  BRA: 0.4015415072927796
  BRD: 0.34624575270488034
normalised_gains:
  BIClong: 0.047136778441506294
  TRIlong: 0.09462864521827509
  BRA: 0.03468042370803369
  BRD: 0.029904628021822005
peak_drive:
  flexors: 0.5457653350395406
  triceps: 0.764077164460361
rest:
  angle_deg: 20.340824604527107
  excitation:
    BIClong: 0.01
    TRIlong: 0.017980531151436878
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
