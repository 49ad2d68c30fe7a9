# The UR5e of ur5e_robust.yaml doing two jobs a user tunes for, given as tasks rather than
# formulas: a pick-and-place through waypoints (minimum-jerk segments, at rest at each) with a
# push on the shoulder while the part is carried, and a recorded welding path (a CSV of joint
# positions at 100 Hz, as a robot logs them: ur5e_weld_path.csv, the seam from a pose left of
# the part to one right of it with a 1.5 Hz weave of the wrist across the seam; its velocities
# and accelerations come from the cubic spline through the samples). The arms, payload,
# friction, limits and baseline gains of ur5e_robust.yaml, with the motors' inertia added.
# The arm is the real one's loop at its real rate (docs/real-arm.md): the e-Series controller's
# 500 Hz cycle, driven in torque through ur_rtde's RTDEControlInterface (PolyScope 5.22+) or
# ros2_control's UR driver at the same rate. The torque computed from the state read at one 2 ms
# cycle reaches the joints at the next (timing.delay 1: the RTDE round trip within the cycle);
# the velocity is the controller's own actual_qd, with a white noise of 1e-3 rad/s assumed
# (Universal Robots publishes no figure); the drives clip at the URDF's efforts. The continuous
# reading has no loop, so the objective is the sampled one.
name: ur5e_task
description: UR5e, a waypoint pick-and-place and a recorded weld path, 0-5 kg payload, +-20 % links, friction

plant:
  model: urdf
  file: ../robots/ur5e.urdf
  payload: {link: tool0, mass: 0, com: [0, 0, 0.05]}   # the controller knows no payload
  nominal:                  # the motors' reflected inertia (rotor x gear ratio^2), which the
                            # URDF cannot hold: an assumption typical of harmonic-drive arms of
                            # this size (Universal Robots publishes none); the true arm has it too
    joints.shoulder_pan_joint.armature: 0.5
    joints.shoulder_lift_joint.armature: 0.5
    joints.elbow_joint.armature: 0.5
    joints.wrist_1_joint.armature: 0.1
    joints.wrist_2_joint.armature: 0.1
    joints.wrist_3_joint.armature: 0.1
  true:                     # the arm of `sltune simulate`: 3 kg at the tool, some friction
    payload.mass: 3
    joints.shoulder_pan_joint.viscous: 3
    joints.shoulder_lift_joint.viscous: 3
    joints.elbow_joint.viscous: 3
    joints.wrist_1_joint.viscous: 0.02
    joints.wrist_2_joint.viscous: 0.02
    joints.wrist_3_joint.viscous: 0.02

simulation:
  step: 0.002               # s: the sampling time (500 Hz, RTDE's and ros2_control's rate)
  horizon: 10               # s
  mode: sampled
  settling_time: 5
  divergence_bound: 1000

timing: {delay: 1}          # the torque from cycle k acts from cycle k + 1

sensing:
  velocity: {from: measured, noise: 0.001}   # rad/s (std): actual_qd, noise assumed

drive:
  saturation: urdf          # the drives clip at the URDF's efforts

disturbance:                # acceleration level, rad/s^2
  constant: {shoulder_pan_joint: 0.2, shoulder_lift_joint: 0.2, elbow_joint: 0.2,
             wrist_1_joint: 0.2, wrist_2_joint: 0.2, wrist_3_joint: 0.2}

cases:
  - name: pick_place
    description: Home, down to the pick, lift, across to the place, down, back; a 0.3 s push on the shoulder at 4.5 s
    initial:
      q: {shoulder_pan_joint: 0, shoulder_lift_joint: -1.5708, elbow_joint: 1.5708,
          wrist_1_joint: -1.5708, wrist_2_joint: -1.5708, wrist_3_joint: 0}
    reference:
      waypoints:
        - {t: 0,   q: {shoulder_pan_joint: 0,    shoulder_lift_joint: -1.5708, elbow_joint: 1.5708,
                       wrist_1_joint: -1.5708, wrist_2_joint: -1.5708, wrist_3_joint: 0}}
        - {t: 1.5, q: {shoulder_pan_joint: -0.8, shoulder_lift_joint: -1.3, elbow_joint: 1.7,
                       wrist_1_joint: -1.97, wrist_2_joint: -1.5708, wrist_3_joint: -0.8}}
        - {t: 2.3, q: {shoulder_pan_joint: -0.8, shoulder_lift_joint: -1.1, elbow_joint: 1.8,
                       wrist_1_joint: -2.27, wrist_2_joint: -1.5708, wrist_3_joint: -0.8}}
        - {t: 2.8, q: {shoulder_pan_joint: -0.8, shoulder_lift_joint: -1.1, elbow_joint: 1.8,
                       wrist_1_joint: -2.27, wrist_2_joint: -1.5708, wrist_3_joint: -0.8}}
        - {t: 3.6, q: {shoulder_pan_joint: -0.8, shoulder_lift_joint: -1.3, elbow_joint: 1.7,
                       wrist_1_joint: -1.97, wrist_2_joint: -1.5708, wrist_3_joint: -0.8}}
        - {t: 6.0, q: {shoulder_pan_joint: 0.8,  shoulder_lift_joint: -1.4, elbow_joint: 1.5,
                       wrist_1_joint: -1.67, wrist_2_joint: -1.5708, wrist_3_joint: 1.0}}
        - {t: 6.8, q: {shoulder_pan_joint: 0.8,  shoulder_lift_joint: -1.2, elbow_joint: 1.6,
                       wrist_1_joint: -1.97, wrist_2_joint: -1.5708, wrist_3_joint: 1.0}}
        - {t: 7.3, q: {shoulder_pan_joint: 0.8,  shoulder_lift_joint: -1.2, elbow_joint: 1.6,
                       wrist_1_joint: -1.97, wrist_2_joint: -1.5708, wrist_3_joint: 1.0}}
        - {t: 8.5, q: {shoulder_pan_joint: 0,    shoulder_lift_joint: -1.5708, elbow_joint: 1.5708,
                       wrist_1_joint: -1.5708, wrist_2_joint: -1.5708, wrist_3_joint: 0}}
    disturbance:
      constant: {shoulder_pan_joint: 0.2, shoulder_lift_joint: 0.2, elbow_joint: 0.2,
                 wrist_1_joint: 0.2, wrist_2_joint: 0.2, wrist_3_joint: 0.2}
      pulses:
        - {coord: shoulder_lift_joint, magnitude: 5, from: 4.5, to: 4.8}
    gains: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

  - name: weld
    description: A recorded weld seam with a weave of the wrist (ur5e_weld_path.csv, 100 Hz)
    initial:
      q: {shoulder_pan_joint: -0.6, shoulder_lift_joint: -1.9, elbow_joint: 2.0,
          wrist_1_joint: -1.7, wrist_2_joint: -1.5708}
    reference: {file: ur5e_weld_path.csv}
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
  modes: [sampled]          # the robot's loop (the continuous reading has none)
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
