<?xml version="1.0"?>
<!-- The pen tasks' table: a 0.5 x 1.0 x 0.6 m box whose origin is its centre (placed at z = 0.3,
     top at 0.6). The reference leaves it dynamic (about 300 kg); we weld it to the world, which a
     0.06 kg pen cannot tell apart (docs/design.md §5.1). -->
<robot name="table" xmlns:safehands="https://safehands.dev/urdf">
  <link name="table">
    <inertial><mass value="300"/><inertia ixx="34" iyy="15.25" izz="31.25" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="table_top" safehands:tag="table"><geometry><box size="0.5 1.0 0.6"/></geometry></collision>
  </link>
</robot>
