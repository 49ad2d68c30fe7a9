# Robust tuning of the SL controller for a Franka Emika Panda (robots/panda.urdf: Franka's
# kinematics and limits, Gaz et al.'s 2019 identified link parameters and sigmoid joint friction,
# the reflected motor inertia of Drake's description: Franka's FR3 values) at its real joint-control rate, 1 kHz,
# for two jobs given as tasks: a pick-and-place through waypoints with a push while the part is
# carried, and a recorded polishing path (panda_polish_path.csv, 100 Hz, as a teach-in logs it).
# True arms carry an unknown part of 0-3 kg in the hand (the Panda's rated payload), have link
# masses and centres of mass within +-10 % of the identified ones, friction within +-30 % and
# motor inertia within +-20 %; within the torque limits (87 N m on joints 1-4, 12 N m on 5-7)
# and joint limits.
# The arm is the real one's loop, not a rigid body behind an ideal wire (docs/real-arm.md):
# - FCI's loop: the torque computed from the state of one 1 ms sample is applied from the next
#   (timing.delay 1); libfranka's rate limiter (1000 N m/s, its kMaxTorqueRate) and its default
#   100 Hz first-order filter of the command (a lag of 1 / (2 pi 100 Hz) = 1.6 ms); the drives
#   clip at the URDF's effort limits.
# - Sensing: 19-bit joint encoders (2 pi / 2^19 = 1.2e-5 rad), the velocity differenced from
#   them through a first-order 100 Hz low-pass (libfranka's lowpassFilter, what most drivers do).
# - Elastic joints (Spong's model): the motor (the armature) behind the harmonic drive's spring.
#   Franka publishes no joint stiffness; assumed 1.5e4 N m/rad on joints 1-4 and 5e3 on 5-7,
#   harmonic drives of this size (Harmonic Drive's CSG-25/-17 catalogue stiffness, 1e4-3e4 and
#   3e3-8e3 N m/rad), uncertain by +-50 %; the transmission damping at a damping ratio of 0.5-1
#   of each joint's own mode at the ready pose, D = 2 zeta sqrt(K m), m = (1/J + 1/B)^-1 of the
#   link's inertia J about the joint (1 / (M^-1)_ii there: 0.27, 0.96, 0.54, 0.48, 0.061, 0.063,
#   0.0048 kg m^2) and the motor's B (the armature): zeta 0.75 +- 0.25, modes of 32-164 Hz.
# The baseline gains are picked by hand: desired error dynamics e'' + 40 e' + 400 e = 0 (a
# double pole at -20 rad/s, settled in about 0.25 s), learning started at those gains, the
# disturbance estimate learning at the error's own rate (alpha_d = 20). The ideal loop's
# baseline learned d-hat five times faster (alpha_d = 100): on this loop that diverges (the
# polishing path at 0.77 s on the true arm), from the springs and the delay together. The design
# box is a decade wider than any gain a rigid-body model of this arm is trusted with: what the
# loop above allows decides the tuned gains, not the box.
name: panda_robust
description: Franka Panda at 1 kHz, waypoint pick-and-place and a recorded polishing path, 0-3 kg part, +-10 % links, friction, motor inertia

plant:
  model: urdf
  file: ../robots/panda.urdf
  payload: {link: panda_link8, mass: 0.73, com: [0, 0, 0.06]}   # the Franka Hand, known
  elastic:                  # the harmonic drives: link and motor coupled by a spring
    stiffness: {panda_joint1: 15000, panda_joint2: 15000, panda_joint3: 15000, panda_joint4: 15000,
                panda_joint5: 5000, panda_joint6: 5000, panda_joint7: 5000}           # N m/rad
    transmission_damping: {panda_joint1: 79, panda_joint2: 112, panda_joint3: 92,     # N m s/rad:
                           panda_joint4: 89, panda_joint5: 23, panda_joint6: 23,      # zeta 0.75
                           panda_joint7: 7.3}
  true:                     # the arm of `sltune simulate`: a 1.5 kg part in the hand
    payload.mass: 2.23

simulation:
  step: 0.001               # s: the sampling time (1 kHz); the plant's RK4 steps as it needs
  horizon: 6                # s
  mode: sampled
  settling_time: 2
  divergence_bound: 1000

timing: {delay: 1}          # FCI: the torque from sample k acts from sample k + 1

sensing:
  position: {resolution: 1.1984e-5}          # rad: 19-bit encoders, 2 pi / 2^19
  velocity: {from: difference, cutoff: 100}  # Hz: first-order low-pass of the difference

drive:
  lag: 0.0016               # s: libfranka's 100 Hz command filter, 1 / (2 pi 100 Hz)
  rate_limit: 1000          # N m/s: libfranka's limitRate (kMaxTorqueRate)
  saturation: urdf          # the drives clip at the URDF's efforts

disturbance:                # acceleration level, rad/s^2: what the model leaves out
  constant: {panda_joint1: 0.2, panda_joint2: 0.2, panda_joint3: 0.2, panda_joint4: 0.2,
             panda_joint5: 0.2, panda_joint6: 0.2, panda_joint7: 0.2}

cases:
  - name: pick_place
    description: Ready pose, down to the pick, lift, across to the place, down; a 0.2 s push on the shoulder at 3.4 s
    initial:
      q: {panda_joint1: 0, panda_joint2: -0.785398, panda_joint3: 0, panda_joint4: -2.356194,
          panda_joint5: 0, panda_joint6: 1.570796, panda_joint7: 0.785398}
    reference:
      waypoints:
        - {t: 0,   q: {panda_joint1: 0,    panda_joint2: -0.785398, panda_joint3: 0,   panda_joint4: -2.356194,
                       panda_joint5: 0,    panda_joint6: 1.570796,  panda_joint7: 0.785398}}
        - {t: 1.2, q: {panda_joint1: -0.6, panda_joint2: -0.3,      panda_joint3: 0,   panda_joint4: -2.2,
                       panda_joint5: 0,    panda_joint6: 1.9,       panda_joint7: 0.2}}
        - {t: 1.8, q: {panda_joint1: -0.6, panda_joint2: -0.1,      panda_joint3: 0,   panda_joint4: -2.1,
                       panda_joint5: 0,    panda_joint6: 2.0,       panda_joint7: 0.2}}
        - {t: 2.2, q: {panda_joint1: -0.6, panda_joint2: -0.1,      panda_joint3: 0,   panda_joint4: -2.1,
                       panda_joint5: 0,    panda_joint6: 2.0,       panda_joint7: 0.2}}
        - {t: 2.8, q: {panda_joint1: -0.6, panda_joint2: -0.3,      panda_joint3: 0,   panda_joint4: -2.2,
                       panda_joint5: 0,    panda_joint6: 1.9,       panda_joint7: 0.2}}
        - {t: 4.2, q: {panda_joint1: 0.7,  panda_joint2: -0.3,      panda_joint3: 0.1, panda_joint4: -2.2,
                       panda_joint5: 0,    panda_joint6: 1.9,       panda_joint7: 1.4}}
        - {t: 4.8, q: {panda_joint1: 0.7,  panda_joint2: -0.1,      panda_joint3: 0.1, panda_joint4: -2.1,
                       panda_joint5: 0,    panda_joint6: 2.0,       panda_joint7: 1.4}}
        - {t: 6.0, q: {panda_joint1: 0.7,  panda_joint2: -0.1,      panda_joint3: 0.1, panda_joint4: -2.1,
                       panda_joint5: 0,    panda_joint6: 2.0,       panda_joint7: 1.4}}
    disturbance:
      constant: {panda_joint1: 0.2, panda_joint2: 0.2, panda_joint3: 0.2, panda_joint4: 0.2,
                 panda_joint5: 0.2, panda_joint6: 0.2, panda_joint7: 0.2}
      pulses:
        - {coord: panda_joint2, magnitude: 5, from: 3.4, to: 3.6}
    gains: {k1d: 400, k2d: 40, alpha1: 100, alpha2: 10, alpha_d: 20, k1_0: 400, k2_0: 40}

  - name: polish
    description: A recorded polishing path, a pad circling and oscillating along a surface (panda_polish_path.csv, 100 Hz)
    initial:
      q: {panda_joint1: -0.5, panda_joint2: -0.785398, panda_joint3: 0, panda_joint4: -2.356194,
          panda_joint5: 0, panda_joint6: 1.570796, panda_joint7: 0.785398}
    reference: {file: panda_polish_path.csv}
    gains: {k1d: 400, k2d: 40, alpha1: 100, alpha2: 10, alpha_d: 20, k1_0: 400, k2_0: 40}

uncertainty:
  parameters:               # true arms: link masses and centres of mass x (1 +- 0.1), the part
                            # in the hand, friction x (1 +- 0.3), motor inertia x (1 +- 0.2),
                            # joint stiffness x (1 +- 0.5), transmission damping zeta 0.5-1
    links.panda_link2.mass: {relative: 0.1}
    links.panda_link2.com.y: {relative: 0.1}
    links.panda_link3.mass: {relative: 0.1}
    links.panda_link3.com.x: {relative: 0.1}
    links.panda_link3.com.y: {relative: 0.1}
    links.panda_link3.com.z: {relative: 0.1}
    links.panda_link4.mass: {relative: 0.1}
    links.panda_link4.com.x: {relative: 0.1}
    links.panda_link4.com.y: {relative: 0.1}
    links.panda_link4.com.z: {relative: 0.1}
    links.panda_link5.mass: {relative: 0.1}
    links.panda_link5.com.y: {relative: 0.1}
    links.panda_link5.com.z: {relative: 0.1}
    links.panda_link6.mass: {relative: 0.1}
    links.panda_link6.com.x: {relative: 0.1}
    links.panda_link7.mass: {relative: 0.1}
    links.panda_link7.com.z: {relative: 0.1}
    payload.mass: {min: 0.73, max: 3.73}
    joints.panda_joint1.sigmoid_amplitude: {relative: 0.3}
    joints.panda_joint2.sigmoid_amplitude: {relative: 0.3}
    joints.panda_joint3.sigmoid_amplitude: {relative: 0.3}
    joints.panda_joint4.sigmoid_amplitude: {relative: 0.3}
    joints.panda_joint5.sigmoid_amplitude: {relative: 0.3}
    joints.panda_joint6.sigmoid_amplitude: {relative: 0.3}
    joints.panda_joint7.sigmoid_amplitude: {relative: 0.3}
    joints.panda_joint1.armature: {relative: 0.2}
    joints.panda_joint2.armature: {relative: 0.2}
    joints.panda_joint3.armature: {relative: 0.2}
    joints.panda_joint4.armature: {relative: 0.2}
    joints.panda_joint5.armature: {relative: 0.2}
    joints.panda_joint6.armature: {relative: 0.2}
    joints.panda_joint7.armature: {relative: 0.2}
    joints.panda_joint1.stiffness: {relative: 0.5}
    joints.panda_joint2.stiffness: {relative: 0.5}
    joints.panda_joint3.stiffness: {relative: 0.5}
    joints.panda_joint4.stiffness: {relative: 0.5}
    joints.panda_joint5.stiffness: {relative: 0.5}
    joints.panda_joint6.stiffness: {relative: 0.5}
    joints.panda_joint7.stiffness: {relative: 0.5}
    joints.panda_joint1.transmission_damping: {relative: 0.333}
    joints.panda_joint2.transmission_damping: {relative: 0.333}
    joints.panda_joint3.transmission_damping: {relative: 0.333}
    joints.panda_joint4.transmission_damping: {relative: 0.333}
    joints.panda_joint5.transmission_damping: {relative: 0.333}
    joints.panda_joint6.transmission_damping: {relative: 0.333}
    joints.panda_joint7.transmission_damping: {relative: 0.333}
  include: [true]
  training:                 # 23 Sobol arms and the true one: three full batches of 8 (AVX-512)
    - {method: sobol, count: 23, seed: 1}
  holdout: {method: uniform, count: 32, seed: 5}       # picks the best of the restarts
  adversarial: {rounds: 2, plants: 4, points: 256, iterations: 0}
                            # the Sobol arms leave corners of the springs unseen: a search of
                            # 256 box points adds the worst arms it finds (without it the
                            # tuned gains are refused: docs/panda.md)
  validation: {method: uniform, count: 128, seed: 2}   # never seen by the tuner

objective:
  modes: [sampled]          # the robot's loop (the continuous reading has none: docs/real-arm.md)
  aggregate: mean
  normalise: problem_gains  # a case's cost is 1 when the tuned gains do as well as the baseline
  combine: worst            # improve on the baseline in every case and mode
  divergence_penalty: 10

constraints:
  condition21_margin: 0.1
  peak_u: {urdf: 0.9}       # 90 % of the URDF's torque limits on every training plant
  no_divergence: true
  joint_limits: true        # no training run past the URDF's <limit lower upper>
  velocity_limits: true     # ... nor faster than its <limit velocity> (2.175-2.61 rad/s)
  bandwidth: {max_hz: 10}   # every pole of the learned loop under 10 Hz along every run

design:                     # a decade past what the loop allows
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
  stall_evals: 60           # a stage ends after 60 evaluations without 0.1 % of gain
  restarts: 1
  seed: 1
