<robot name="joints">
  <link name="base"/>
  <joint name="f" type="floating"><parent link="base"/><child link="a"/></joint>
  <link name="a"/>
  <joint name="p" type="planar"><parent link="a"/><child link="b"/></joint>
  <link name="b"/>
  <joint name="m" type="revolute"><parent link="b"/><child link="c"/><mimic joint="p"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <link name="c"/>
  <joint name="twice" type="fixed"><parent link="base"/><child link="c"/></joint>
</robot>
