<robot name="tree">
  <link name="base"/>
  <joint name="a" type="revolute"><parent link="base"/><child link="l1"/>
    <origin xyz="0 0 0.1" rpy="0.1 0.2 0.3"/><axis xyz="0.3 -0.4 1"/>
    <limit lower="-1" upper="1" effort="10" velocity="1"/><dynamics damping="0.5"/></joint>
  <link name="l1"><inertial><origin xyz="0 0 0.1" rpy="0 0.5 0"/><mass value="2"/>
    <inertia ixx="0.02" ixy="0.001" ixz="0" iyy="0.03" iyz="0" izz="0.01"/></inertial></link>
  <joint name="b" type="prismatic"><parent link="l1"/><child link="l2"/>
    <axis xyz="1 0 0"/><limit lower="0" upper="0.5" effort="50" velocity="1"/></joint>
  <link name="l2"><inertial><mass value="1"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"/></inertial></link>
  <joint name="c" type="continuous"><parent link="l1"/><child link="l3"/>
    <origin xyz="0.2 0 0"/><axis xyz="0 1 0"/></joint>
  <link name="l3"><inertial><mass value="0.5"/>
    <inertia ixx="0.004" ixy="0" ixz="0" iyy="0.004" iyz="0" izz="0.002"/></inertial></link>
  <joint name="tool" type="fixed"><parent link="l3"/><child link="tip"/></joint>
  <link name="tip"><inertial><mass value="0"/>
    <inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>
</robot>
