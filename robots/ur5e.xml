<!--
  Universal Robots UR5e as MJCF, for `plant: {model: mjcf}` (problems/ur5e_mjcf.yaml).

  The arm of robots/ur5e.urdf, digit for digit: the same joint origins (a URDF joint's
  origin is its child body's pos and euler here; eulerseq="XYZ" is URDF's fixed-axis
  roll-pitch-yaw), masses, centres of mass, inertia tensors and limits; see that file for
  where each figure comes from. Written the way the MuJoCo Menagerie writes its arms
  (universal_robots_ur5e/ur5e.xml): default classes for the joints and the actuators,
  position servos with force ranges (150 N m on the three large joints, 28 N m on the
  wrist, as the URDF's efforts), armature on every joint.

  What is this example's, not Universal Robots': the armature (0.1 kg m^2, the Menagerie's
  figure for this arm: a reflected rotor inertia) and the viscous damping (1 N m s/rad on
  the large joints, 0.1 on the wrist). MJCF has no joint velocity limits.

  No meshes and no geoms: sltune reads only the tree, and the inertias are given
  (inertiafromgeom="false"). The servos are MuJoCo's; sltune reads only their force ranges
  (its own controller drives the joints).
-->
<mujoco model="ur5e">
  <compiler angle="radian" eulerseq="XYZ" autolimits="true" inertiafromgeom="false"/>

  <default>
    <default class="ur5e">
      <joint axis="0 0 1" armature="0.1" range="-6.283185307179586 6.283185307179586"/>
      <general biastype="affine" ctrlrange="-6.2831 6.2831"/>
      <default class="size3">
        <joint damping="1"/>
        <general gainprm="2000" biasprm="0 -2000 -400" forcerange="-150 150"/>
      </default>
      <default class="size1">
        <joint damping="0.1"/>
        <general gainprm="500" biasprm="0 -500 -100" forcerange="-28 28"/>
      </default>
    </default>
  </default>

  <worldbody>
    <body name="base" childclass="ur5e">
      <body name="shoulder_link" pos="0 0 0.1625" euler="0 0 3.141592653589793">
        <inertial pos="0 -0.00193 -0.02561" mass="3.761"
                  diaginertia="0.010267499999999999 0.010267499999999999 0.00666"/>
        <joint name="shoulder_pan_joint" class="size3"/>
        <body name="upper_arm_link" euler="1.570796327 0 0">
          <inertial pos="-0.2125 0 0.11336" euler="0 1.570796326794897 0" mass="8.058"
                    diaginertia="0.13388583541666665 0.13388583541666665 0.0151074"/>
          <joint name="shoulder_lift_joint" class="size3"/>
          <body name="forearm_link" pos="-0.425 0 0">
            <inertial pos="-0.2422 0 0.0265" euler="0 1.570796326794897 0" mass="2.846"
                      diaginertia="0.03120936758333333 0.03120936758333333 0.004095"/>
            <joint name="elbow_joint" class="size3"
                   range="-3.141592653589793 3.141592653589793"/>
            <body name="wrist_1_link" pos="-0.3922 0 0.1333">
              <inertial pos="0 -0.01634 -0.0018" mass="1.37"
                        diaginertia="0.0025599 0.0025599 0.0021942"/>
              <joint name="wrist_1_joint" class="size1"/>
              <body name="wrist_2_link" pos="0 -0.0997 -2.044881182297852e-11"
                    euler="1.570796327 0 0">
                <inertial pos="0 0.01634 -0.0018" mass="1.3"
                          diaginertia="0.0025599 0.0025599 0.0021942"/>
                <joint name="wrist_2_joint" class="size1"/>
                <body name="wrist_3_link" pos="0 0.09959999999999999 -2.042830148012698e-11"
                      euler="1.570796326589793 3.141592653589793 3.141592653589793">
                  <inertial pos="0 0 -0.001159" mass="0.365"
                            diaginertia="0.00009890414008333333 0.00009890414008333333 0.0001321171875"/>
                  <joint name="wrist_3_joint" class="size1"/>
                  <body name="tool0"/>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>

  <actuator>
    <general class="size3" name="shoulder_pan" joint="shoulder_pan_joint"/>
    <general class="size3" name="shoulder_lift" joint="shoulder_lift_joint"/>
    <general class="size3" name="elbow" joint="elbow_joint" ctrlrange="-3.1415 3.1415"/>
    <general class="size1" name="wrist_1" joint="wrist_1_joint"/>
    <general class="size1" name="wrist_2" joint="wrist_2_joint"/>
    <general class="size1" name="wrist_3" joint="wrist_3_joint"/>
  </actuator>
</mujoco>
