<?xml version="1.0"?>
<!-- The Hand Over egg: ellipsoid with semi-axes 0.03 x 0.03 x 0.04 m at density 500 kg/m^3
     (the reference's egg.xml): m = 500 * 4/3 pi abc = 0.0754 kg, I = m (b^2 + c^2) / 5 etc. -->
<robot name="egg" xmlns:safehands="https://safehands.dev/urdf">
  <link name="egg">
    <inertial><mass value="0.075398"/>
      <inertia ixx="3.76991e-05" iyy="3.76991e-05" izz="2.71434e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <safehands:ellipsoid name="egg" radii="0.03 0.03 0.04" tag="object" friction="1"/>
  </link>
</robot>
