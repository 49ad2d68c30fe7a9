<robot name="r">
  <link name="base"/>
  <link name="a"
</robot>
