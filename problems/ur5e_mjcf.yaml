# A robot brought as MJCF: the UR5e of robots/ur5e.xml, written the way the MuJoCo Menagerie
# writes its arms (default classes, position servos with force ranges, armature and damping on
# every joint), read through MuJoCo's own compiler (docs/mjcf.md). The jobs, loop and true arms
# are ur5e_task.yaml's: a waypoint pick-and-place with a push on the shoulder and a recorded
# weld path, on the e-Series controller's 500 Hz cycle with one cycle of delay, a noisy
# measured velocity and drives that clip at the MJCF's force ranges. The controller's model is
# the MJCF's: its armature (0.1 kg m^2) and damping (1 and 0.1 N m s/rad) are known; the true
# arms carry 0-5 kg and more friction. Check the tuned gains in MuJoCo with `sltune crosscheck`.
name: ur5e_mjcf
description: UR5e from MJCF, a waypoint pick-and-place and a recorded weld path, 0-5 kg payload, +-20 % links, friction

plant:
  model: mjcf
  file: ../robots/ur5e.xml
  payload: {link: tool0, mass: 0, com: [0, 0, 0.05]}   # the controller knows no payload
  true:                     # the arm of `sltune simulate`: 3 kg at the tool, more friction
    payload.mass: 3
    joints.shoulder_pan_joint.viscous: 3
    joints.shoulder_lift_joint.viscous: 3
    joints.elbow_joint.viscous: 3
    joints.wrist_1_joint.viscous: 0.2
    joints.wrist_2_joint.viscous: 0.2
    joints.wrist_3_joint.viscous: 0.2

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
  saturation: urdf          # the drives clip at the MJCF's force ranges (the robot file's)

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
    joints.shoulder_pan_joint.viscous: {min: 1, max: 3}   # the MJCF's damping and up to 3x
    joints.shoulder_lift_joint.viscous: {min: 1, max: 3}
    joints.elbow_joint.viscous: {min: 1, max: 3}
    joints.wrist_1_joint.viscous: {min: 0.1, max: 0.3}
    joints.wrist_2_joint.viscous: {min: 0.1, max: 0.3}
    joints.wrist_3_joint.viscous: {min: 0.1, max: 0.3}
  include: [true]
  training:
    - {method: sobol, count: 32, seed: 1}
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
  peak_u: {urdf: 0.9}       # 90 % of the MJCF's force ranges on every training plant (the
                            #   verdict holds unseen plants to the limits themselves)
  no_divergence: true
  joint_limits: true        # no training run past the MJCF's joint ranges
  bandwidth: {max_hz: 5}    # every pole of the learned loop under 5 Hz along every run

design:                     # a decade past what the loop allows: the cap below binds, not the box
  k1d:     {min: 1, max: 20000, scale: log}
  k2d:     {min: 0.1, max: 2000, scale: log}
  alpha1:  {min: 0.0001, max: 100000, scale: log}
  alpha2:  {min: 0.0001, max: 10000, scale: log}
  alpha_d: {min: 0.0001, max: 10000, scale: log}
  k1_0:    {min: 1, max: 20000, scale: log}
  k2_0:    {min: 0.1, max: 2000, scale: log}
  start: {k1d: 4, k2d: 4, alpha1: 2, alpha2: 0.5, alpha_d: 4, k1_0: 4, k2_0: 4}

optimizer:
  stages: [nlopt:LN_SBPLX, nlopt:LN_COBYLA]
  max_evals: 600
  restarts: 1
  seed: 1
