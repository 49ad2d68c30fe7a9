# Robust tuning of the SL controller for the paper's PPR robot: one gain set for Cases I-III
# that works on true plants within +-40 % of the controller's nominal model (Table 2), in both the
# continuous and the sampled-data implementation. The cases keep the paper's gains, which are
# the baseline the tuned gains are compared against.
name: ppr_robust
description: Paper Cases I-III, robust over +-40 % parameter mismatch, both implementations

plant:
  model: ppr
  true:    {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}   # Table 1 [kg, kg, kg, kg m^2, m]
  nominal: {m1: 4, m2: 8,  m3: 12, J3: 1.7, l: 0.8}   # Table 2: the controller's model

simulation:
  step: 0.05              # s: RK4 step and sampling time
  horizon: 70             # s
  mode: continuous        # continuous | sampled
  settling_time: 20       # s: start of the "settled" statistics in summary.json
  divergence_bound: 1000  # a run whose |q_i| or |qdot_i| exceeds this has diverged

# Shared by every case (a case may give its own).
disturbance:              # acceleration level: m/s^2 on x, y and rad/s^2 on theta
  constant: {x: 0.5, y: 0.5, theta: 0.5}
initial:
  q:    {x: 0, y: 0, theta: 0}
  qdot: {x: 0, y: 0, theta: 0}

cases:
  - name: case_I
    description: Tracking sinusoidal trajectories
    reference:
      x:     {cos: {amplitude: 1, omega: 1}}                   # cos t [m]
      y:     {sin: {amplitude: 1, omega: 0.25}}                # sin(t/4) [m]
      theta: {unit: deg, cos: {amplitude: 45, omega: 0.5}}     # 45 cos(t/2) [deg]
    gains: {k1d: 1, k2d: 2, alpha1: 10.5, alpha2: 0.2, alpha_d: 10.5, k1_0: 1, k2_0: 1}

  - name: case_II
    description: Tracking constant trajectories
    reference:
      x:     {constant: 1}
      y:     {constant: 2}
      theta: {unit: deg, constant: 90}
    gains: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

  - name: case_III
    description: Tracking under a large external disturbance (extra 2 m/s^2 on x, 30-31 s)
    reference:
      x:     {constant: 1}
      y:     {constant: 2}
      theta: {unit: deg, constant: 90}
    disturbance:
      constant: {x: 0.5, y: 0.5, theta: 0.5}
      pulses:
        - {coord: x, magnitude: 2, from: 30, to: 31}
    gains: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

uncertainty:
  parameters:               # true plants: nominal x (1 +- 0.4) on every parameter
    m1: {relative: 0.4}
    m2: {relative: 0.4}
    m3: {relative: 0.4}
    J3: {relative: 0.4}
    l:  {relative: 0.4}
  include: [true]           # Table 1 is always in the training set, judged on its own
  # Chosen by measurement on a selection set of 256 uniform plants (seed 3, neither this
  # validation set nor the held-out one): the 32 corners as stability-only (scored, the paper's
  # gains diverge on some and they push the tuner to timid gains: Case I ISE 1.08x the paper's)
  # beside 64 interior Sobol plants. 32 Sobol plants let the peaks generalise worse (Case III
  # u_theta 1.18x on the selection set); 128 or 256, or extra plants only for the peak limits,
  # left the search infeasible or at 0.92-1.2 within the same budget. As `role: constraint`
  # (held to the peak budget, outside the cost) the corners leave it 5 % infeasible at 0.925
  # (README, "Robustness and the mean").
  training:
    - {method: corners, role: stability}
    - {method: sobol, count: 64, seed: 1}
  holdout: {method: uniform, count: 256, seed: 5}      # picks the best of the restarts
  validation: {method: uniform, count: 256, seed: 2}   # never seen by the tuner

objective:
  modes: [continuous, sampled]
  error_weights: {x: 1, y: 1, theta: 1}
  effort_weights: {x: 0, y: 0, theta: 0}
  aggregate: mean
  normalise: problem_gains  # a case's cost is 1 when the tuned gains do as well as the paper's
  combine: worst            # improve on the paper in every case and mode: the largest ratio
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1   # (k2+ad)(k1+ad k2d) - k1d ad >= 0.1 at the initial gains
  peak_u_relative: 1.10     # the actuator budget: peak |u| <= 1.10 x the paper's gains', per
  peak_u_relative_to: set   #   case, mode and coordinate, largest over the training plants and
                            #   on the true plant itself
  peak_u_unseen: 1.25       # what the held-out plants may reach (they measure ~1.2 at the
                            #   optimum: holding 1.14 there costs ~4 points of Case II ISE)
  worst_cost_relative: 1.0  # the costliest training plant no costlier than the paper's
  no_divergence: true
  settled_rms_unseen: 3.0   # the verdict accepts a settled RMS error up to 3x the paper's
                            #   (Case I: 2.65x, 2.83x on Table 1); not a training constraint.
                            #   The paper's Case I gains learn 2.5x faster than one set for all
                            #   cases can: no allowance below 2 was met with the peak budget, and
                            #   every design tuned with one (2.0: ISE 0.896) nears instability
                            #   on the light corner of the box in Case I sampled (README, "The
                            #   price of settled error").

design:                     # log-scaled search boxes
  k1d:     {min: 0.1, max: 20}
  k2d:     {min: 0.1, max: 20}
  alpha1:  {min: 0.0001, max: 20}
  alpha2:  {min: 0.0001, max: 20}
  alpha_d: {min: 0.0001, max: 20}
  k1_0:    {min: 0.1, max: 20}
  k2_0:    {min: 0.1, max: 20}
  start: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

optimizer:                  # a simplex search (inside AUGLAG), then COBYLA to meet the
  stages: [nlopt:LN_SBPLX, nlopt:LN_COBYLA]   # constraints exactly, one run from the start
  max_evals: 3000                             # (the held-out plants still check it)
  restarts: 1
  seed: 1                   # Measured on the 256 validation plants (mean / worst / peak ratio
                            # against the paper's gains): 1 run of 3000 evaluations a stage
                            # 0.846 / 0.812 / 1.14 after 3,170 evaluations; 3 runs of 4000
                            # 0.845 / 0.811 / 1.14 after 12,706 (4x the time); 2 runs of 3000
                            # 0.846 / 0.812 / 1.14; 1 run of 1500 0.857 / 0.965 / 1.15.
                            # Since the 8-plant tree reduction (other last bits in the sums):
                            # 1 run 0.850 / 0.849 / 1.14 after 3,253 (3500 or 4000 the same).
