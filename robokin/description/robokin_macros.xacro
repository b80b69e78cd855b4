<?xml version="1.0"?>
<!--
  robokin's xacro macro library: the building blocks of every generated arm.

  The arm files (<arm>.urdf.xacro) call these macros with literal numbers only:
  robokin validates every value before writing it, and no user text is ever
  placed where xacro would evaluate it.
-->
<robot xmlns:xacro="http://www.ros.org/wiki/xacro">

  <xacro:macro name="robokin_material" params="name rgba">
    <material name="${name}"><color rgba="${rgba}"/></material>
  </xacro:macro>

  <!-- A link with its visuals (block "shapes") and an inertial about its centre of mass. -->
  <xacro:macro name="robokin_link" params="name mass com ixx ixy ixz iyy iyz izz **shapes">
    <link name="${name}">
      <xacro:insert_block name="shapes"/>
      <inertial>
        <origin xyz="${com}" rpy="0 0 0"/>
        <mass value="${mass}"/>
        <inertia ixx="${ixx}" ixy="${ixy}" ixz="${ixz}" iyy="${iyy}" iyz="${iyz}" izz="${izz}"/>
      </inertial>
    </link>
  </xacro:macro>

  <!-- A link that is only a frame (no body). -->
  <xacro:macro name="robokin_frame" params="name">
    <link name="${name}"/>
  </xacro:macro>

  <xacro:macro name="robokin_cylinder" params="xyz rpy radius length material">
    <visual>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><cylinder radius="${radius}" length="${length}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <xacro:macro name="robokin_box" params="xyz rpy size material">
    <visual>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <geometry><box size="${size}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <xacro:macro name="robokin_sphere" params="xyz radius material">
    <visual>
      <origin xyz="${xyz}" rpy="0 0 0"/>
      <geometry><sphere radius="${radius}"/></geometry>
      <material name="${material}"/>
    </visual>
  </xacro:macro>

  <!-- A revolute or prismatic joint about the z axis of its (child) joint frame. -->
  <xacro:macro name="robokin_joint" params="name type parent child xyz rpy lower upper effort velocity">
    <joint name="${name}" type="${type}">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
      <axis xyz="0 0 1"/>
      <limit lower="${lower}" upper="${upper}" effort="${effort}" velocity="${velocity}"/>
    </joint>
  </xacro:macro>

  <xacro:macro name="robokin_fixed" params="name parent child xyz rpy">
    <joint name="${name}" type="fixed">
      <parent link="${parent}"/>
      <child link="${child}"/>
      <origin xyz="${xyz}" rpy="${rpy}"/>
    </joint>
  </xacro:macro>

  <!-- Closed chains: the loop closure (origins of two frames coincide) and the passive joints,
       as top-level records that URDF parsers ignore and robokin reads back. -->
  <xacro:macro name="robokin_loop" params="frame_a frame_b">
    <robokin_loop frame_a="${frame_a}" frame_b="${frame_b}"/>
  </xacro:macro>

  <xacro:macro name="robokin_passive" params="joint">
    <robokin_passive joint="${joint}"/>
  </xacro:macro>

  <!-- MuJoCo reads a plain URDF but fuses fixed links and drops visuals without this. -->
  <xacro:macro name="robokin_mujoco">
    <mujoco><compiler discardvisual="false" fusestatic="false"/></mujoco>
  </xacro:macro>

</robot>
