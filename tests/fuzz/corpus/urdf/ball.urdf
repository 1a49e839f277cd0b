<?xml version="1.0"?>
<!-- A ball for Hand Over (the paper's object): radius 0.03 m at the egg's density 500 kg/m^3
     (the paper gives no size): m = 0.056549 kg, I = 2/5 m r^2. -->
<robot name="ball" xmlns:safehands="https://safehands.dev/urdf">
  <link name="ball">
    <inertial><mass value="0.056549"/>
      <inertia ixx="2.03578e-05" iyy="2.03578e-05" izz="2.03578e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="ball" safehands:tag="object"><geometry><sphere radius="0.03"/></geometry></collision>
  </link>
</robot>
