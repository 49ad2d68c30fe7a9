# A user's own arm, end to end: a KUKA LBR iiwa 14 (robots/iiwa14.urdf: Drake's
# iiwa14_no_collision.urdf, a maker-style URDF sltune did not write) at the 1 kHz of KUKA's Fast
# Robot Interface, picking a part of 0-2 kg at 1.8 s and placing it at 5.2 s, pushed on the
# shoulder while it carries it, and weaving along a second path. Numbers KUKA does not publish
# are assumed, and say so:
# - FRI's loop: the torque from one 1 ms sample acts from the next (timing.delay 1); encoders of
#   2 pi / 2^20 rad (assumed); the velocity differenced through a first-order 100 Hz low-pass;
#   the drives clip at the URDF's efforts (320, 320, 176, 176, 110, 40, 40 N m).
# - Elastic joints (Spong's model, docs/real-arm.md): harmonic drives of 1.5e4 N m/rad on
#   joints 1-4 and 5e3 on 5-7 (assumed, the Panda's values: the same drive sizes), +-50 %;
#   transmission damping near a damping ratio of 0.75, +-33 %; motor inertia behind the spring
#   (armature, assumed: 1, 1, 0.5, 0.5, 0.2, 0.1, 0.1 kg m^2), +-20 %.
# - A known 0.9 kg gripper (payload); the part (grasp) the controller's model never holds.
# - Link masses and the z of their centres of mass +-10 %, the URDF's joint damping (0.5 N m s/rad)
#   +-30 %.
# The loop's bandwidth is capped at 10 Hz (constraints.bandwidth), an octave under the joints'
# own modes. The baseline: e'' + 40 e' + 400 e = 0, d-hat at the error's rate (the Panda's).
name: iiwa_pick
description: KUKA iiwa 14 at 1 kHz, a 0-2 kg part picked at 1.8 s and placed at 5.2 s with a 25 N m push, and a weave; real loop

plant:
  model: urdf
  file: ../robots/iiwa14.urdf
  payload: {link: iiwa_link_ee, mass: 0.9, com: [0, 0, 0.04]}   # the gripper, known
  grasp: {link: iiwa_link_ee, mass: 1.0, com: [0, 0, 0.1]}      # the part
  elastic:
    stiffness: {iiwa_joint_1: 15000, iiwa_joint_2: 15000, iiwa_joint_3: 15000, iiwa_joint_4: 15000,
                iiwa_joint_5: 5000, iiwa_joint_6: 5000, iiwa_joint_7: 5000}           # N m/rad
    transmission_damping: {iiwa_joint_1: 130, iiwa_joint_2: 130, iiwa_joint_3: 90,    # N m s/rad
                           iiwa_joint_4: 90, iiwa_joint_5: 24, iiwa_joint_6: 15,
                           iiwa_joint_7: 10}
  nominal:                  # motors (the armature): the true arm's too
    joints.iiwa_joint_1.armature: 1.0
    joints.iiwa_joint_2.armature: 1.0
    joints.iiwa_joint_3.armature: 0.5
    joints.iiwa_joint_4.armature: 0.5
    joints.iiwa_joint_5.armature: 0.2
    joints.iiwa_joint_6.armature: 0.1
    joints.iiwa_joint_7.armature: 0.1

simulation:
  step: 0.001
  horizon: 7
  mode: sampled
  settling_time: 2
  divergence_bound: 1000

timing: {delay: 1}
sensing:
  position: {resolution: 6e-6}
  velocity: {from: difference, cutoff: 100}
drive:
  saturation: urdf

disturbance:
  constant: {iiwa_joint_1: 0.2, iiwa_joint_2: 0.2, iiwa_joint_3: 0.2, iiwa_joint_4: 0.2,
             iiwa_joint_5: 0.2, iiwa_joint_6: 0.2, iiwa_joint_7: 0.2}

cases:
  - name: pick_place
    description: Ready pose, down to the part, grasp at 1.8 s, lift, across, down, release at 5.2 s; 25 N m on the shoulder at 3.6 s
    initial:
      q: {iiwa_joint_1: 0, iiwa_joint_2: 0.6, iiwa_joint_3: 0, iiwa_joint_4: -1.2,
          iiwa_joint_5: 0, iiwa_joint_6: 1.0, iiwa_joint_7: 0}
    reference:
      waypoints:
        - {t: 0,   q: {iiwa_joint_1: 0,    iiwa_joint_2: 0.6, iiwa_joint_3: 0, iiwa_joint_4: -1.2,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.0, iiwa_joint_7: 0}}
        - {t: 1.2, q: {iiwa_joint_1: -0.4, iiwa_joint_2: 0.8, iiwa_joint_3: 0, iiwa_joint_4: -1.0,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.1, iiwa_joint_7: -0.3}}
        - {t: 1.8, q: {iiwa_joint_1: -0.4, iiwa_joint_2: 0.9, iiwa_joint_3: 0, iiwa_joint_4: -0.9,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.2, iiwa_joint_7: -0.3}}
        - {t: 2.2, q: {iiwa_joint_1: -0.4, iiwa_joint_2: 0.9, iiwa_joint_3: 0, iiwa_joint_4: -0.9,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.2, iiwa_joint_7: -0.3}}
        - {t: 2.8, q: {iiwa_joint_1: -0.4, iiwa_joint_2: 0.7, iiwa_joint_3: 0, iiwa_joint_4: -1.1,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.1, iiwa_joint_7: -0.3}}
        - {t: 4.4, q: {iiwa_joint_1: 0.5,  iiwa_joint_2: 0.7, iiwa_joint_3: 0.1, iiwa_joint_4: -1.1,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.1, iiwa_joint_7: 0.4}}
        - {t: 5.0, q: {iiwa_joint_1: 0.5,  iiwa_joint_2: 0.9, iiwa_joint_3: 0.1, iiwa_joint_4: -0.9,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.2, iiwa_joint_7: 0.4}}
        - {t: 7.0, q: {iiwa_joint_1: 0.5,  iiwa_joint_2: 0.9, iiwa_joint_3: 0.1, iiwa_joint_4: -0.9,
                       iiwa_joint_5: 0,    iiwa_joint_6: 1.2, iiwa_joint_7: 0.4}}
    grasp: {from: 1.8, to: 5.2}
    disturbance:
      constant: {iiwa_joint_1: 0.2, iiwa_joint_2: 0.2, iiwa_joint_3: 0.2, iiwa_joint_4: 0.2,
                 iiwa_joint_5: 0.2, iiwa_joint_6: 0.2, iiwa_joint_7: 0.2}
      pulses:
        - {coord: iiwa_joint_2, torque: 25, from: 3.6, to: 3.8}    # N m: a push on the shoulder
    gains: {k1d: 400, k2d: 40, alpha1: 100, alpha2: 10, alpha_d: 20, k1_0: 400, k2_0: 40}

  - name: weave
    description: A weave about the ready pose on joints 1, 2, 4 and 6 (0.3 rad, 0.24-0.4 Hz)
    initial:
      q: {iiwa_joint_1: 0, iiwa_joint_2: 0.6, iiwa_joint_3: 0, iiwa_joint_4: -1.2,
          iiwa_joint_5: 0, iiwa_joint_6: 1.0, iiwa_joint_7: 0}
    reference:
      iiwa_joint_1: {sin: {amplitude: 0.3, omega: 1.5}}
      iiwa_joint_2: {constant: 0.6, sin: {amplitude: 0.2, omega: 2.5}}
      iiwa_joint_3: {constant: 0}
      iiwa_joint_4: {constant: -1.2, sin: {amplitude: 0.3, omega: 2.0}}
      iiwa_joint_5: {constant: 0}
      iiwa_joint_6: {constant: 1.0, sin: {amplitude: 0.3, omega: 2.5}}
      iiwa_joint_7: {constant: 0}
    gains: {k1d: 400, k2d: 40, alpha1: 100, alpha2: 10, alpha_d: 20, k1_0: 400, k2_0: 40}

uncertainty:
  parameters:               # 40: link masses and centres x (1 +- 0.1), the part 0-2 kg,
                            # damping x (1 +- 0.3), motors x (1 +- 0.2), springs x (1 +- 0.5),
                            # transmission damping x (1 +- 0.33) on the big joints
    links.iiwa_link_1.mass: {relative: 0.1}
    links.iiwa_link_2.mass: {relative: 0.1}
    links.iiwa_link_3.mass: {relative: 0.1}
    links.iiwa_link_4.mass: {relative: 0.1}
    links.iiwa_link_5.mass: {relative: 0.1}
    links.iiwa_link_6.mass: {relative: 0.1}
    links.iiwa_link_7.mass: {relative: 0.1}
    links.iiwa_link_1.com.z: {relative: 0.1}
    links.iiwa_link_2.com.z: {relative: 0.1}
    links.iiwa_link_3.com.z: {relative: 0.1}
    links.iiwa_link_4.com.z: {relative: 0.1}
    links.iiwa_link_5.com.z: {relative: 0.1}
    links.iiwa_link_6.com.z: {relative: 0.1}
    links.iiwa_link_7.com.z: {relative: 0.1}
    grasp.mass: {min: 0, max: 2}
    joints.iiwa_joint_1.viscous: {relative: 0.3}
    joints.iiwa_joint_2.viscous: {relative: 0.3}
    joints.iiwa_joint_3.viscous: {relative: 0.3}
    joints.iiwa_joint_4.viscous: {relative: 0.3}
    joints.iiwa_joint_5.viscous: {relative: 0.3}
    joints.iiwa_joint_6.viscous: {relative: 0.3}
    joints.iiwa_joint_7.viscous: {relative: 0.3}
    joints.iiwa_joint_1.armature: {relative: 0.2}
    joints.iiwa_joint_2.armature: {relative: 0.2}
    joints.iiwa_joint_3.armature: {relative: 0.2}
    joints.iiwa_joint_4.armature: {relative: 0.2}
    joints.iiwa_joint_5.armature: {relative: 0.2}
    joints.iiwa_joint_6.armature: {relative: 0.2}
    joints.iiwa_joint_7.armature: {relative: 0.2}
    joints.iiwa_joint_1.stiffness: {relative: 0.5}
    joints.iiwa_joint_2.stiffness: {relative: 0.5}
    joints.iiwa_joint_3.stiffness: {relative: 0.5}
    joints.iiwa_joint_4.stiffness: {relative: 0.5}
    joints.iiwa_joint_5.stiffness: {relative: 0.5}
    joints.iiwa_joint_6.stiffness: {relative: 0.5}
    joints.iiwa_joint_7.stiffness: {relative: 0.5}
    joints.iiwa_joint_1.transmission_damping: {relative: 0.333}
    joints.iiwa_joint_2.transmission_damping: {relative: 0.333}
    joints.iiwa_joint_3.transmission_damping: {relative: 0.333}
    joints.iiwa_joint_4.transmission_damping: {relative: 0.333}
  include: [true]
  training:
    - {method: sobol, count: 23, seed: 1}
  holdout: {method: uniform, count: 32, seed: 5}
  adversarial: {rounds: 2, plants: 4, points: 256, iterations: 0}
  validation: {method: uniform, count: 128, seed: 2}

objective:
  modes: [sampled]
  aggregate: mean
  normalise: problem_gains
  combine: worst
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1
  peak_u: {urdf: 0.9}
  no_divergence: true
  joint_limits: true
  velocity_limits: true     # the URDF's <limit velocity>: 1.31-2.36 rad/s
  bandwidth: {max_hz: 10}   # every pole of the learned loop under 10 Hz along every run

design:
  k1d:     {min: 1, max: 20000, scale: log}
  k2d:     {min: 1, max: 2000, scale: log}
  alpha1:  {min: 0.01, max: 100000, scale: log}
  alpha2:  {min: 0.01, max: 10000, scale: log}
  alpha_d: {min: 0.01, max: 10000, scale: log}
  k1_0:    {min: 1, max: 20000, scale: log}
  k2_0:    {min: 1, max: 2000, scale: log}
  start: {k1d: 400, k2d: 40, alpha1: 100, alpha2: 10, alpha_d: 20, k1_0: 400, k2_0: 40}

optimizer:
  stages: [nlopt:LN_SBPLX, nlopt:LN_COBYLA]
  max_evals: 300
  stall_evals: 60
  restarts: 1
  seed: 1
