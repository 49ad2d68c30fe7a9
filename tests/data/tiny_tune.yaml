# A small robust-tuning problem for the tests (the structure of problems/ppr_robust.yaml on a
# 6 s horizon): two cases, +-20 % mismatch, 5 training plants, both implementations.
name: tiny_tune
description: Two short PPR cases, robust over +-20 % parameter mismatch, both implementations

plant:
  model: ppr
  true:    {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}   # Table 1
  nominal: {m1: 4, m2: 8,  m3: 12, J3: 1.7, l: 0.8}   # Table 2

simulation:
  step: 0.05
  horizon: 6
  mode: continuous
  settling_time: 3
  divergence_bound: 1000

disturbance:
  constant: {x: 0.5, y: 0.5, theta: 0.5}
initial:
  q:    {x: 0, y: 0, theta: 0}
  qdot: {x: 0, y: 0, theta: 0}

cases:
  - name: wave
    description: Sinusoidal references like the paper's Case I
    reference:
      x:     {cos: {amplitude: 1, omega: 1}}
      y:     {sin: {amplitude: 1, omega: 0.25}}
      theta: {unit: deg, cos: {amplitude: 45, omega: 0.5}}
    gains: {k1d: 1, k2d: 2, alpha1: 10.5, alpha2: 0.2, alpha_d: 10.5, k1_0: 1, k2_0: 1}

  - name: hold
    description: Constant set-points like the paper's Case II
    reference:
      x:     {constant: 1}
      y:     {constant: 2}
      theta: {unit: deg, constant: 90}
    gains: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

uncertainty:
  parameters:
    m1: {relative: 0.2}
    m2: {relative: 0.2}
    m3: {relative: 0.2}
    J3: {relative: 0.2}
    l:  {relative: 0.2}
  include: [true]
  training: {method: sobol, count: 4, seed: 1}
  validation: {method: uniform, count: 8, seed: 2}

objective:
  modes: [continuous, sampled]
  error_weights: {x: 1, y: 1, theta: 1}
  effort_weights: {x: 0, y: 0, theta: 0}
  aggregate: mean
  normalise: problem_gains
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1   # (k2+ad)(k1+ad k2d) - k1d ad >= 0.1 at the initial gains
  peak_u_relative: 1.5      # peak |u| at most 1.5 x that of the problem's own gains
  no_divergence: false

design:
  k1d:     {min: 0.1, max: 20}
  k2d:     {min: 0.1, max: 20}
  alpha1:  {min: 0.01, max: 20}
  alpha2:  {min: 0.01, max: 20}
  alpha_d: {min: 0.01, max: 20}
  k1_0:    {min: 0.1, max: 20}
  k2_0:    {min: 0.1, max: 20}
  start: {k1d: 1, k2d: 1.2, alpha1: 1.5, alpha2: 0.2, alpha_d: 1.5, k1_0: 1, k2_0: 1}

optimizer:
  stages: [nlopt:LN_COBYLA]
  max_evals: 40
  seed: 1
