# SL controller gains written by sltune; a ROS 2 parameters file.
sl_controller:
  ros__parameters:
    k1d: 1.3220837981456344
    k2d: 1.7406244637760324
    alpha1: 0.1844373655070217
    alpha2: 0.17852451668857108
    alpha_d: 4.848967969117434
    k1_0: 1.1110713819988236
    k2_0: 1.1977070949005435
    sltune:
      "case_names": "case_I case_II case_III"
      "condition21_margin": "51.34288763843289"
      "description": "Paper Cases I-III, robust over +-40 % parameter mismatch, both implementations"
      "feasible": "false"
      "modes": "continuous, sampled"
      "objective": "0.8692114084749969"
      "optimizer": "nlopt:LN_SBPLX -> nlopt:LD_SLSQP"
      "problem": "ppr_robust"
      "sample_time": "0.05"
      "seed": "1"
