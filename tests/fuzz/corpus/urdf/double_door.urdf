<?xml version="1.0"?>
<!-- The Close the Door double door, our own primitives from the reference's PartNet-Mobility door (docs/design.md §5): a frame fixed to
     the base (rpy (pi/2, 0, -pi/2)), two 0.44 x 0.925 x 0.018 m leaves (3.66 kg each at density
     500) on the reference hinges (origins and axes in the frame link, limits [0, pi/2]), each
     with a handle bar on both faces near its inner edge, tagged "handle". The frame is on the
     base link, in the base (actor) frame. Door shapes have friction 0.1; the door feels no
     gravity (its asset option) and the hinges are passive. -->
<robot name="double_door" xmlns:safehands="https://safehands.dev/urdf">
  <link name="base">
    <inertial><mass value="10"/><inertia ixx="1" iyy="1" izz="1" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="post_right" safehands:tag="frame" safehands:friction="0.1">
      <origin xyz="0 0.455 0.015"/><geometry><box size="0.06 0.03 0.96"/></geometry></collision>
    <collision name="post_left" safehands:tag="frame" safehands:friction="0.1">
      <origin xyz="0 -0.455 0.015"/><geometry><box size="0.06 0.03 0.96"/></geometry></collision>
    <collision name="lintel" safehands:tag="frame" safehands:friction="0.1">
      <origin xyz="0 0 -0.48"/><geometry><box size="0.06 0.94 0.03"/></geometry></collision>
  </link>
  <link name="frame">
    <inertial><mass value="1"/><inertia ixx="0.1" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial>
  </link>
  <joint name="frame_weld" type="fixed"><parent link="base"/><child link="frame"/>
    <origin xyz="0 0 0" rpy="1.5708 0 -1.5708"/></joint>
  <link name="leaf_1">
    <inertial><origin xyz="0.22 -0.4625 0"/><mass value="3.663"/>
      <inertia ixx="0.261276" iyy="0.059194" izz="0.320274" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="leaf_1" safehands:tag="door" safehands:friction="0.1">
      <origin xyz="0.22 -0.4625 0"/><geometry><box size="0.44 0.925 0.018"/></geometry></collision>
    <safehands:capsule name="handle_1_front" radius="0.01" length="0.12" xyz="0.39 -0.5 0.04" rpy="1.5708 0 0" tag="handle" friction="0.1"/>
    <safehands:capsule name="handle_1_back" radius="0.01" length="0.12" xyz="0.39 -0.5 -0.04" rpy="1.5708 0 0" tag="handle" friction="0.1"/>
    <collision name="handle_1_posts" safehands:tag="handle" safehands:friction="0.1">
      <origin xyz="0.39 -0.5 0"/><geometry><box size="0.012 0.012 0.07"/></geometry></collision>
  </link>
  <joint name="joint_1" type="revolute"><parent link="frame"/><child link="leaf_1"/>
    <origin xyz="-0.42653 0.48329 0.00846"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="100"/></joint>
  <link name="leaf_2">
    <inertial><origin xyz="-0.22 -0.4625 0"/><mass value="3.663"/>
      <inertia ixx="0.261276" iyy="0.059194" izz="0.320274" ixy="0" ixz="0" iyz="0"/></inertial>
    <collision name="leaf_2" safehands:tag="door" safehands:friction="0.1">
      <origin xyz="-0.22 -0.4625 0"/><geometry><box size="0.44 0.925 0.018"/></geometry></collision>
    <safehands:capsule name="handle_2_front" radius="0.01" length="0.12" xyz="-0.39 -0.5 0.04" rpy="1.5708 0 0" tag="handle" friction="0.1"/>
    <safehands:capsule name="handle_2_back" radius="0.01" length="0.12" xyz="-0.39 -0.5 -0.04" rpy="1.5708 0 0" tag="handle" friction="0.1"/>
    <collision name="handle_2_posts" safehands:tag="handle" safehands:friction="0.1">
      <origin xyz="-0.39 -0.5 0"/><geometry><box size="0.012 0.012 0.07"/></geometry></collision>
  </link>
  <joint name="joint_2" type="revolute"><parent link="frame"/><child link="leaf_2"/>
    <origin xyz="0.42041 0.48329 0.00560"/><axis xyz="0 1 0"/>
    <limit lower="0" upper="1.5708" effort="100" velocity="100"/></joint>
</robot>
