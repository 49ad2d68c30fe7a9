# Robust tuning of the SL controller for a Universal Robots UR5e (robots/ur5e.urdf, the maker's
# published kinematics and masses, the description package's inertia estimates) in joint space: one gain set for sinusoidal tracking and a
# pick-and-place set-point under a pulse, in both the continuous and the sampled-data
# implementation, over true arms that carry an unknown payload of 0-5 kg, have link masses and
# centres of mass within +-20 % of the URDF's and joint friction the model does not have, within
# the URDF's effort limits (150 N m on the three large joints, 28 N m on the wrist).
# The baseline gains are picked by hand: desired error dynamics e'' + 4 e' + 4 e = 0 (a double
# pole at -2 rad/s, settled in about 2.5 s), learning started at those gains, rates as in
# problems/arm2_demo.yaml.
name: ur5e_robust
description: UR5e, joint tracking and pick-and-place, 0-5 kg payload, +-20 % links, friction

plant:
  model: urdf
  file: ../robots/ur5e.urdf
  payload: {link: tool0, mass: 0, com: [0, 0, 0.05]}   # the controller knows no payload
  true:                     # the arm of `sltune simulate`: 3 kg at the tool, some friction
    payload.mass: 3
    joints.shoulder_pan_joint.viscous: 3
    joints.shoulder_lift_joint.viscous: 3
    joints.elbow_joint.viscous: 3
    joints.wrist_1_joint.viscous: 0.02
    joints.wrist_2_joint.viscous: 0.02
    joints.wrist_3_joint.viscous: 0.02

simulation:
  step: 0.01                # s: RK4 step and sampling time (100 Hz)
  horizon: 10               # s
  mode: continuous
  settling_time: 5
  divergence_bound: 1000

disturbance:                # acceleration level, rad/s^2
  constant: {shoulder_pan_joint: 0.2, shoulder_lift_joint: 0.2, elbow_joint: 0.2,
             wrist_1_joint: 0.2, wrist_2_joint: 0.2, wrist_3_joint: 0.2}

cases:
  - name: track
    description: Every joint tracks a sinusoid about a working pose
    initial:
      q: {shoulder_lift_joint: -1.5708, elbow_joint: 1.5708, wrist_1_joint: -1.5708,
          wrist_2_joint: -1.5708}
    reference:
      shoulder_pan_joint:  {sin: {amplitude: 0.5, omega: 1.0}}
      shoulder_lift_joint: {constant: -1.5708, sin: {amplitude: 0.3, omega: 0.8}}
      elbow_joint:         {constant: 1.5708, sin: {amplitude: 0.4, omega: 1.2}}
      wrist_1_joint:       {constant: -1.5708, sin: {amplitude: 0.5, omega: 1.5}}
      wrist_2_joint:       {constant: -1.5708, sin: {amplitude: 0.5, omega: 1.5}}
      wrist_3_joint:       {sin: {amplitude: 0.8, omega: 2.0}}
    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

  - name: pick_place
    description: From a pick pose to a place pose, a 0.3 s push on the shoulder at 6 s
    initial:
      q: {shoulder_pan_joint: -0.8, shoulder_lift_joint: -1.2, elbow_joint: 1.8,
          wrist_1_joint: -2.2, wrist_2_joint: -1.5708}
    reference:
      shoulder_pan_joint:  {constant: 0.8}
      shoulder_lift_joint: {constant: -1.6}
      elbow_joint:         {constant: 1.4}
      wrist_1_joint:       {constant: -1.4}
      wrist_2_joint:       {constant: -1.5708}
      wrist_3_joint:       {constant: 1.0}
    disturbance:
      constant: {shoulder_pan_joint: 0.2, shoulder_lift_joint: 0.2, elbow_joint: 0.2,
                 wrist_1_joint: 0.2, wrist_2_joint: 0.2, wrist_3_joint: 0.2}
      pulses:
        - {coord: shoulder_lift_joint, magnitude: 5, from: 6, to: 6.3}
    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

uncertainty:
  parameters:               # true arms: every link mass and the non-zero components of its
                            # centre of mass x (1 +- 0.2), an unknown payload, joint friction
    links.shoulder_link.mass: {relative: 0.2}
    links.shoulder_link.com.y: {relative: 0.2}
    links.shoulder_link.com.z: {relative: 0.2}
    links.upper_arm_link.mass: {relative: 0.2}
    links.upper_arm_link.com.x: {relative: 0.2}
    links.upper_arm_link.com.z: {relative: 0.2}
    links.forearm_link.mass: {relative: 0.2}
    links.forearm_link.com.x: {relative: 0.2}
    links.forearm_link.com.z: {relative: 0.2}
    links.wrist_1_link.mass: {relative: 0.2}
    links.wrist_1_link.com.y: {relative: 0.2}
    links.wrist_1_link.com.z: {relative: 0.2}
    links.wrist_2_link.mass: {relative: 0.2}
    links.wrist_2_link.com.y: {relative: 0.2}
    links.wrist_2_link.com.z: {relative: 0.2}
    links.wrist_3_link.mass: {relative: 0.2}
    links.wrist_3_link.com.z: {relative: 0.2}
    payload.mass: {min: 0, max: 5}
    joints.shoulder_pan_joint.viscous: {min: 0, max: 3}
    joints.shoulder_lift_joint.viscous: {min: 0, max: 3}
    joints.elbow_joint.viscous: {min: 0, max: 3}
    joints.wrist_1_joint.viscous: {min: 0, max: 0.02}   # the URDF has no rotor inertia: more is stiff at 100 Hz
    joints.wrist_2_joint.viscous: {min: 0, max: 0.02}   # the URDF has no rotor inertia: more is stiff at 100 Hz
    joints.wrist_3_joint.viscous: {min: 0, max: 0.02}   # the URDF has no rotor inertia: more is stiff at 100 Hz
  include: [true]
  training:
    - {method: sobol, count: 48, seed: 1}
  holdout: {method: uniform, count: 128, seed: 5}      # picks the best of the restarts
  validation: {method: uniform, count: 256, seed: 2}   # never seen by the tuner

objective:
  modes: [continuous, sampled]
  aggregate: mean
  normalise: problem_gains  # a case's cost is 1 when the tuned gains do as well as the baseline
  combine: worst            # improve on the baseline in every case and mode
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1
  peak_u: {urdf: 0.9}       # 90 % of the URDF's effort limits on every training plant (the
                            #   verdict holds unseen plants to the limits themselves)
  no_divergence: true
  joint_limits: true        # no training run past the URDF's <limit lower upper>

design:
  k1d:     {min: 0.1, max: 100}
  k2d:     {min: 0.1, max: 100}
  alpha1:  {min: 0.0001, max: 50}
  alpha2:  {min: 0.0001, max: 50}
  alpha_d: {min: 0.0001, max: 50}
  k1_0:    {min: 0.1, max: 100}
  k2_0:    {min: 0.1, max: 100}
  start: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

optimizer:
  stages: [nlopt:LN_SBPLX, nlopt:LN_COBYLA]
  max_evals: 600
  restarts: 2
  seed: 1
