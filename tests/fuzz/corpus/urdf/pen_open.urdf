<?xml version="1.0"?>
<!-- The pen of the open pen cap task, our own primitives from the reference's pen (docs/design.md §5.1): a base link,
     the pen body welded to it (rpy (pi/2, 0, -pi/2); along its y axis from -0.159 to 0.200,
     radius 0.011) and the cap on a prismatic joint along the body's -y axis (y from -0.172 to
     -0.040, radius 0.012). cap on the body, free to slide 0.492 m off (limits [0, 0.492]). Masses are our estimate of the reference's ~0.06 kg. -->
<robot name="pen_open" xmlns:safehands="https://safehands.dev/urdf">
  <link name="base">
    <inertial><mass value="0.001"/><inertia ixx="1e-8" iyy="1e-8" izz="1e-8" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <link name="body">
    <inertial><origin xyz="0 0.0205 0"/><mass value="0.05"/>
      <inertia ixx="5.3943e-04" iyy="3.025e-06" izz="5.3943e-04" ixy="0" ixz="0" iyz="0"/></inertial>
    <safehands:capsule name="pen_body" radius="0.011" length="0.337" xyz="0 0.0205 0" rpy="1.5708 0 0" tag="pen_body"/>
  </link>
  <joint name="body_weld" type="fixed"><parent link="base"/><child link="body"/>
    <origin xyz="0 0 0" rpy="1.5708 0 -1.5708"/></joint>
  <link name="cap">
    <inertial><origin xyz="0 -0.106 0"/><mass value="0.012"/>
      <inertia ixx="1.7856e-05" iyy="8.64e-07" izz="1.7856e-05" ixy="0" ixz="0" iyz="0"/></inertial>
    <safehands:capsule name="pen_cap" radius="0.012" length="0.108" xyz="0 -0.106 0" rpy="1.5708 0 0" tag="pen_cap"/>
  </link>
  <joint name="cap_joint" type="prismatic"><parent link="body"/><child link="cap"/>
    <origin xyz="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.492" effort="1" velocity="1"/></joint>
</robot>
