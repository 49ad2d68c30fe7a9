# A tuning problem whose optimum is known in closed form, for testing the optimiser back-ends.
# The controller's model is the plant itself and nothing disturbs it, so feedback linearisation
# is exact and, with learning switched off, every coordinate's error obeys e'' + k2 e' + k1 e = 0
# from e(0) = r, e'(0) = 0 (eqs. 9-10). Its ISE is r^2 (k1 + k2^2) / (2 k1 k2): decreasing in
# k1 and smallest at k2 = sqrt(k1). With k1_0 in [0.5, 4] and k2_0 in [0.5, 8] the optimum is
# k1_0 = 4 (the bound), k2_0 = 2.
name: known_optimum
description: Exact model, no disturbance, no learning; optimum k1_0 = 4, k2_0 = 2

plant:
  model: ppr
  true:    {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}
  nominal: {m1: 5, m2: 10, m3: 15, J3: 1.5, l: 0.5}

simulation:
  step: 0.01
  horizon: 12

cases:
  - name: step
    reference:
      x:     {constant: 0.5}
      y:     {constant: 0.3}
      theta: {constant: 0.2}
    gains: {k1d: 1, k2d: 1, alpha1: 0, alpha2: 0, alpha_d: 0, k1_0: 1, k2_0: 1}

uncertainty:
  include: [true]

objective:
  modes: [continuous]
  aggregate: mean

constraints:
  condition21_margin: 0.1

design:
  k1d:     {fixed: 1}
  k2d:     {fixed: 1}
  alpha1:  {fixed: 0}
  alpha2:  {fixed: 0}
  alpha_d: {fixed: 0}
  k1_0:    {min: 0.5, max: 4}
  k2_0:    {min: 0.5, max: 8}
  start: {k1d: 1, k2d: 1, alpha1: 0, alpha2: 0, alpha_d: 0, k1_0: 1, k2_0: 1}

optimizer:
  stages: [nlopt:LN_COBYLA]
  max_evals: 300
