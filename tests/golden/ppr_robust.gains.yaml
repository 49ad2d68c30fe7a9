# SL controller gains written by sltune; a ROS 2 parameters file.
sl_controller:
  ros__parameters:
    k1d: 1.3220837981513718
    k2d: 1.74062446378623
    alpha1: 0.1844373654829411
    alpha2: 0.17852451668717612
    alpha_d: 4.848967969264996
    k1_0: 1.111071382026339
    k2_0: 1.1977070949012016
    sltune:
      "case_names": "case_I case_II case_III"
      "condition21_margin": "51.34288764164414"
      "description": "Paper Cases I-III, robust over +-40 % parameter mismatch, both implementations"
      "feasible": "false"
      "modes": "continuous, sampled"
      "objective": "0.8692114084725576"
      "optimizer": "nlopt:LN_SBPLX -> nlopt:LD_SLSQP"
      "problem": "ppr_robust"
      "sample_time": "0.05"
      "seed": "1"
