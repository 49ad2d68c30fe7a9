# The shape of problems/ppr_robust.yaml at a fraction of its cost, for the tests that run whole
# tunes in the sanitizer build (signals, kill -9 and resume): two of its cases (Case II left out,
# Case III's pulse moved into a 20 s horizon), a few training plants beside the stability-only
# corners of a 3-parameter box, a held-out and a validation set, both implementations, the same
# constraints and optimiser pipeline.
name: ppr_small
description: Paper Cases I and III on 20 s, robust over +-40 % mismatch in 3 parameters, both implementations

plant:
  model: ppr
  true:    {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}   # Table 1 [kg, kg, kg, kg m^2, m]
  nominal: {m1: 4, m2: 8,  m3: 12, J3: 1.7, l: 0.8}   # Table 2: the controller's model

simulation:
  step: 0.05              # s: RK4 step and sampling time
  horizon: 20             # s
  mode: continuous        # continuous | sampled
  settling_time: 10       # s: start of the "settled" statistics in summary.json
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

  - name: case_III
    description: Tracking under a large external disturbance (extra 2 m/s^2 on x, 12-13 s)
    reference:
      x:     {constant: 1}
      y:     {constant: 2}
      theta: {unit: deg, constant: 90}
    disturbance:
      constant: {x: 0.5, y: 0.5, theta: 0.5}
      pulses:
        - {coord: x, magnitude: 2, from: 12, to: 13}
    gains: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

uncertainty:
  parameters:
    m3: {relative: 0.4}
    J3: {relative: 0.4}
    l:  {relative: 0.4}
  include: [true]
  training:
    - {method: corners, role: stability}
    - {method: sobol, count: 4, seed: 1}
  holdout: {method: uniform, count: 8, seed: 5}
  validation: {method: uniform, count: 16, seed: 2}

objective:
  modes: [continuous, sampled]
  error_weights: {x: 1, y: 1, theta: 1}
  effort_weights: {x: 0, y: 0, theta: 0}
  aggregate: mean
  normalise: problem_gains  # a case's cost is 1 when the tuned gains do as well as the paper's
  combine: worst            # improve on the paper in every case and mode: the largest ratio
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1
  peak_u_relative: 1.10
  peak_u_relative_to: set
  peak_u_unseen: 1.25
  worst_cost_relative: 1.0
  no_divergence: true
  settled_rms_unseen: 3.0

design:                     # log-scaled search boxes
  k1d:     {min: 0.1, max: 20}
  k2d:     {min: 0.1, max: 20}
  alpha1:  {min: 0.0001, max: 20}
  alpha2:  {min: 0.0001, max: 20}
  alpha_d: {min: 0.0001, max: 20}
  k1_0:    {min: 0.1, max: 20}
  k2_0:    {min: 0.1, max: 20}
  start: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

optimizer:
  stages: [nlopt:LN_SBPLX, nlopt:LN_COBYLA]
  max_evals: 3000
  restarts: 1
  seed: 1
