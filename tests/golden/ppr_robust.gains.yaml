# SL controller gains written by sltune; a ROS 2 parameters file.
sl_controller:
  ros__parameters:
    k1d: 2.387023973911575
    k2d: 3.425048598031367
    alpha1: 0.13681987452478922
    alpha2: 0.43531479770935494
    alpha_d: 2.8052993230256322
    k1_0: 0.44146546256820346
    k2_0: 4.398952154011013
    sltune:
      "condition21_margin": "65.70462377856917"
      "description": "Paper Cases I-III, robust over +-40 % parameter mismatch, both implementations"
      "feasible": "false"
      "objective": "0.9668275866801537"
      "optimizer": "nlopt:LN_SBPLX -> nlopt:LD_SLSQP"
      "problem": "ppr_robust"
      "seed": "1"
