<robot name="bad">
  <link name="base"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="a"/>
    <origin xyz="0 1e400 0"/><axis xyz="0 0 0"/><limit lower="1" upper="-1" effort="-1" velocity="1"/></joint>
  <link name="a"><inertial><origin xyz="nan 0 0"/><mass value="inf"/>
    <inertia ixx="-1" ixy="1e300" ixz="0" iyy="1" iyz="0" izz="3"/></inertial></link>
</robot>
