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
  include: [true]           # Table 1 is always in the training set
  training:                 # scored (cost and peak-|u| limits); role: stability would only
    - {method: corners}     #   check for divergence. The 32 corners are the extreme plants,
    - {method: sobol, count: 16, seed: 1}   # Sobol points fill the box.
  validation: {method: uniform, count: 256, seed: 2}

objective:
  modes: [continuous, sampled]
  error_weights: {x: 1, y: 1, theta: 1}
  effort_weights: {x: 0, y: 0, theta: 0}
  aggregate: mean
  normalise: problem_gains  # a case's cost is 1 when the tuned gains do as well as the paper's
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1   # (k2+ad)(k1+ad k2d) - k1d ad >= 0.1 at the initial gains
  peak_u_relative: 1.0      # peak |u| per case, mode and coordinate no higher than the paper
  peak_u_relative_to: set   # gains' largest over the training set (or: on each plant)
  no_divergence: true

design:                     # log-scaled search boxes
  k1d:     {min: 0.1, max: 20}
  k2d:     {min: 0.1, max: 20}
  alpha1:  {min: 0.01, max: 20}
  alpha2:  {min: 0.01, max: 20}
  alpha_d: {min: 0.01, max: 20}
  k1_0:    {min: 0.1, max: 20}
  k2_0:    {min: 0.1, max: 20}
  start: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

optimizer:                  # a simplex search (inside AUGLAG), then COBYLA to meet the
  stages: [nlopt:LN_SBPLX, nlopt:LN_COBYLA]   # constraints exactly
  max_evals: 300
  seed: 1
