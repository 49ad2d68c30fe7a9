# A small robust-tuning problem of a URDF robot for the tests (the two-link arm of
# robots/arm2.urdf on a 3 s horizon): a payload at the tip and a nominal model that overrides
# two of the URDF's values, so that a gain file must record them for its controller.
name: tiny_urdf_tune
description: The two-link arm of its URDF, a payload, two nominal overrides, both implementations

plant:
  model: urdf
  file: ../../robots/arm2.urdf
  payload: {link: tip, mass: 0.2, com: [0.05, 0, 0]}
  coulomb_velocity: 0.2
  nominal:
    links.link2.mass: 1.2
    joints.q2.viscous: 0.05
  true:
    links.link1.mass: 2.0
    links.link2.mass: 1.5
    payload.mass: 0.5

simulation:
  step: 0.01
  horizon: 3
  mode: sampled
  settling_time: 1
  divergence_bound: 1000

disturbance:
  constant: {q1: 0.3, q2: -0.2}

cases:
  - name: swing
    reference:
      q1: {unit: deg, constant: 30, sin: {amplitude: 40, omega: 0.8}}
      q2: {unit: deg, cos: {amplitude: 30, omega: 1.2}}
    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

uncertainty:
  parameters:
    links.link1.mass: {relative: 0.2}
    links.link2.mass: {relative: 0.2}
  include: [true]
  training: {method: sobol, count: 2, seed: 1}
  validation: {method: uniform, count: 4, seed: 2}

objective:
  modes: [continuous, sampled]
  aggregate: mean
  normalise: problem_gains
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1

design:
  k1d:     {min: 0.1, max: 20}
  k2d:     {min: 0.1, max: 20}
  alpha1:  {min: 0.01, max: 20}
  alpha2:  {min: 0.01, max: 20}
  alpha_d: {min: 0.01, max: 20}
  k1_0:    {min: 0.1, max: 20}
  k2_0:    {min: 0.1, max: 20}
  start: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

optimizer:
  stages: [nlopt:LN_COBYLA]
  max_evals: 10
  seed: 1
