<?xml version="1.0"?>
<!--
  Franka Emika Panda (7-axis arm, no hand) - a plain, self-contained URDF for use as a
  rigid-body dynamics plant.  No meshes, visuals or collisions; no xacro.  Every number
  below is a published value, copied digit for digit; none is tuned here.

  * Kinematics and limits: frankaemika/franka_ros, franka_description/robots/common/
    franka_arm.xacro and panda/joint_limits.yaml (commit c11f000c): the joint origins
    (Franka's modified Denavit-Hartenberg table written as URDF origins), position limits,
    velocity limits (2.175 rad/s on joints 1-4, 2.61 rad/s on 5-7) and torque limits
    (87 N m on joints 1-4, 12 N m on 5-7).  panda_link8 is the flange, 0.107 m along
    link 7's z axis (fixed); a payload is attached there by the problem file.
  * Link masses, centres of mass and inertia tensors: C. Gaz, M. Cognetti, A. Oliva,
    P. Robuffo Giordano and A. De Luca, "Dynamic Identification of the Franka Emika Panda
    Robot With Retrieval of Feasible Parameters Using Penalty-Based Optimization", IEEE
    Robotics and Automation Letters 4(4), 2019, the feasible parameter set p-hat of the
    supplementary material (Tables VIII and IX; also marcocognetti/FrankaEmikaPandaDynModel,
    commit 24d85ce4).  Centres of mass are in the link frames (the URDF's panda_link1..7),
    the tensors about the centre of mass in the link frame's axes (inertial rpy 0).  The
    identification is by link-side torque sensors, so these parameters hold no motor
    inertia.  Link 1's centre-of-mass z is unidentifiable (rotation about z) and is 0 there.
  * Joint friction: the same paper's sigmoid friction model and its identified phi_1,
    phi_2, phi_3 per joint (also get_FrictionTorque.m of that repository), written as
    <sltune:sigmoid_friction amplitude="phi_1" slope="phi_2" offset="phi_3"/> on each joint:
        tau_f(qd) = phi_1 / (1 + exp(-phi_2 (qd + phi_3))) - phi_1 / (1 + exp(-phi_2 phi_3)),
    zero at rest, tending to about +-phi_1 / 2 at speed, with no viscous term.  URDF readers
    other than sltune ignore the element.
  * Motor inertia reflected through the gears (armature): Drake's Franka description,
    RobotLocomotion/models franka_description/urdf/panda_arm.urdf (commit 4723170e), whose
    README says the reflected inertia is "provided by Franka for the FR-3": rotor inertia
    6.05721456e-5 (joints 1-2), 4.62474144e-5 (3-4), 2.05544064e-5 kg m^2 (5-7), gear ratio
    100, so 0.6057, 0.4625 and 0.2055 kg m^2 at the joint.  They are FR3 values (Franka
    publishes none for the Panda itself); a problem file treats them as uncertain.
  * panda_link0 is the fixed base: no <inertial> (it never moves).
  Units: m, rad, kg, kg m^2, N m, rad/s.  Every joint axis is z of its child frame.
-->
<robot name="panda" xmlns:drake="http://drake.mit.edu" xmlns:sltune="https://sltune.invalid/urdf">
  <link name="panda_link0"/>
  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 0" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169" izz="0.009117"/>
    </inertial>
  </link>
  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704" izz="0.025995"/>
    </inertial>
  </link>
  <link name="panda_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805" izz="0.01083"/>
    </inertial>
  </link>
  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641" izz="0.028323"/>
    </inertial>
  </link>
  <link name="panda_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229" izz="0.008627"/>
    </inertial>
  </link>
  <link name="panda_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341" izz="0.005433"/>
    </inertial>
  </link>
  <link name="panda_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741" izz="0.004815"/>
    </inertial>
  </link>
  <!-- the flange: massless -->
  <link name="panda_link8"/>
  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87.0" velocity="2.175"/>
    <sltune:sigmoid_friction amplitude="0.54615" slope="5.1181" offset="0.039533"/>
  </joint>
  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" effort="87.0" velocity="2.175"/>
    <sltune:sigmoid_friction amplitude="0.87224" slope="9.0657" offset="0.025882"/>
  </joint>
  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="87.0" velocity="2.175"/>
    <sltune:sigmoid_friction amplitude="0.64068" slope="10.136" offset="-0.04607"/>
  </joint>
  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" effort="87.0" velocity="2.175"/>
    <sltune:sigmoid_friction amplitude="1.2794" slope="5.5903" offset="0.036194"/>
  </joint>
  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12.0" velocity="2.61"/>
    <sltune:sigmoid_friction amplitude="0.83904" slope="8.3469" offset="0.026226"/>
  </joint>
  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" effort="12.0" velocity="2.61"/>
    <sltune:sigmoid_friction amplitude="0.30301" slope="17.133" offset="-0.021047"/>
  </joint>
  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" effort="12.0" velocity="2.61"/>
    <sltune:sigmoid_friction amplitude="0.56489" slope="10.336" offset="0.0035526"/>
  </joint>
  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>
  <transmission name="panda_tran1">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor1">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="6.05721456e-05"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>
  <transmission name="panda_tran2">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor2">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="6.05721456e-05"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>
  <transmission name="panda_tran3">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor3">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="4.62474144e-05"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>
  <transmission name="panda_tran4">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint4">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor4">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="4.62474144e-05"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>
  <transmission name="panda_tran5">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint5">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor5">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="2.05544064e-05"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>
  <transmission name="panda_tran6">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint6">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor6">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="2.05544064e-05"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>
  <transmission name="panda_tran7">
    <type>transmission_interface/SimpleTransmission</type>
    <joint name="panda_joint7">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
    </joint>
    <actuator name="panda_motor7">
      <hardwareInterface>hardware_interface/EffortJointInterface</hardwareInterface>
      <mechanicalReduction>100</mechanicalReduction>
      <drake:rotor_inertia value="2.05544064e-05"/>
      <drake:gear_ratio value="100.0"/>
    </actuator>
  </transmission>
</robot>
