# A planar two-link revolute arm with gravity under the same SL controller: shows that the
# toolkit is not tied to the PPR robot. The nominal model is off by 10-25 % on every parameter.
name: arm2_demo
description: Two-link arm, sinusoidal joint tracking and a set-point, paper-style gains

plant:
  model: arm2
  # masses [kg], lengths and centre-of-mass distances [m], inertias about the CoM [kg m^2], g [m/s^2]
  true:    {m1: 2.0, m2: 1.5, l1: 1.0, l2: 0.8, lc1: 0.5, lc2: 0.4, I1: 0.17, I2: 0.08, g: 9.81}
  nominal: {m1: 1.6, m2: 1.8, l1: 1.0, l2: 0.8, lc1: 0.45, lc2: 0.45, I1: 0.2, I2: 0.07, g: 9.81}

simulation:
  step: 0.01
  horizon: 30
  mode: continuous
  settling_time: 10
  divergence_bound: 1000

disturbance:
  constant: {q1: 0.3, q2: -0.2}   # rad/s^2
initial:
  q:    {q1: 0, q2: 0}
  qdot: {q1: 0, q2: 0}

cases:
  - name: swing
    description: Both joints track sinusoids
    reference:
      q1: {unit: deg, constant: 30, sin: {amplitude: 40, omega: 0.8}}
      q2: {unit: deg, cos: {amplitude: 30, omega: 1.2}}
    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

  - name: hold
    description: Hold a set-point against gravity and a pulse on the elbow
    reference:
      q1: {unit: deg, constant: 45}
      q2: {unit: deg, constant: -30}
    disturbance:
      constant: {q1: 0.3, q2: -0.2}
      pulses:
        - {coord: q2, magnitude: 3, from: 15, to: 16}
    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}
