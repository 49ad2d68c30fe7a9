# SL controller gains written by sltune; a ROS 2 parameters file.
sl_controller:
  ros__parameters:
    k1d: 1.322083798150335
    k2d: 1.7406244637879036
    alpha1: 0.1844373654791441
    alpha2: 0.1785245166867364
    alpha_d: 4.848967969258588
    k1_0: 1.1110713820254126
    k2_0: 1.1977070949044841
    sltune:
      "condition21_margin": "51.3428876416038"
      "description": "Paper Cases I-III, robust over +-40 % parameter mismatch, both implementations"
      "feasible": "false"
      "objective": "0.8692114084732956"
      "optimizer": "nlopt:LN_SBPLX -> nlopt:LD_SLSQP"
      "problem": "ppr_robust"
      "seed": "1"
