<?xml version="1.0"?>
<!-- The 2PUS-2PRS reference mechanism (MODEL_2PUS_2PRS.md) as a xacro: one limb macro, the
     architecture parameters as xacro args (SI). Expanded with the default args it describes the
     same machine as models/urdf/pm_2pus_2prs.urdf (pm-dhj model 2pus-2prs); tests check that
     both give the same Jacobians. Set a parameter with the option xacro-arg, e.g. ra:=0.25
     (pm-dhj info FILE and two dashes before xacro-arg). -->
<robot name="pm_2pus_2prs" xmlns:xacro="http://www.ros.org/wiki/xacro"
       xmlns:pm="https://github.com/pm-dhj/closed-loop-urdf">
  <xacro:arg name="ra" default="0.2"/>
  <xacro:arg name="rb" default="0.45"/>
  <xacro:arg name="l" default="0.687"/>
  <xacro:arg name="home_z" default="0.15"/>
  <xacro:property name="ra" value="$(arg ra)"/>
  <xacro:property name="rb" value="$(arg rb)"/>
  <xacro:property name="l" value="$(arg l)"/>
  <xacro:property name="home_z" value="$(arg home_z)"/>
  <!-- rise of a rod at the home pose, and the slider position that puts its end on the platform -->
  <xacro:property name="rise" value="${sqrt(l**2 - (rb - ra)**2)}"/>
  <xacro:property name="q_home" value="${home_z - rise}"/>
  <!-- tilt of a rod from the vertical at home (toward the centre) -->
  <xacro:property name="tilt" value="${atan2(ra - rb, rise)}"/>

  <xacro:macro name="inertial" params="mass">
    <inertial>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <mass value="${mass}"/>
      <inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/>
    </inertial>
  </xacro:macro>

  <xacro:macro name="revolute" params="name parent child axis">
    <joint name="${name}" type="revolute">
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <parent link="${parent}"/>
      <child link="${child}"/>
      <axis xyz="${axis}"/>
      <limit lower="-3.0" upper="3.0" effort="1000.0" velocity="10.0"/>
    </joint>
  </xacro:macro>

  <!-- limb n at angle phi: actuated slider along z at A_n = rb (cos phi, sin phi, 0), then a
       universal joint (kind="pus": axes world x, then y) or a revolute along world x
       (kind="prs"), then the rod of length l to the spherical joint on the platform -->
  <xacro:macro name="limb" params="n phi kind">
    <link name="carriage_${n}">
      <xacro:inertial mass="0.1"/>
      <visual>
        <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
        <geometry><box size="0.04 0.04 0.03"/></geometry>
        <material name="slider"><color rgba="0.9 0.6 0.1 1"/></material>
      </visual>
    </link>
    <joint name="slider_${n}" type="prismatic">
      <origin xyz="${rb * cos(phi)} ${rb * sin(phi)} 0.0" rpy="0.0 0.0 0.0"/>
      <parent link="base"/>
      <child link="carriage_${n}"/>
      <axis xyz="0.0 0.0 1.0"/>
      <limit lower="${-2 * l}" upper="${2 * l}" effort="1000.0" velocity="10.0"/>
    </joint>
    <xacro:if value="${kind == 'pus'}">
      <link name="ucross_${n}"><xacro:inertial mass="0.01"/></link>
      <xacro:revolute name="u_${n}_x" parent="carriage_${n}" child="ucross_${n}" axis="1.0 0.0 0.0"/>
      <xacro:revolute name="u_${n}_y" parent="ucross_${n}" child="rod_${n}" axis="0.0 1.0 0.0"/>
    </xacro:if>
    <xacro:if value="${kind == 'prs'}">
      <xacro:revolute name="r_${n}" parent="carriage_${n}" child="rod_${n}" axis="1.0 0.0 0.0"/>
    </xacro:if>
    <link name="rod_${n}">
      <xacro:inertial mass="0.1"/>
      <visual>
        <origin xyz="${(ra - rb) * cos(phi) / 2} ${(ra - rb) * sin(phi) / 2} ${rise / 2}"
                rpy="${-sin(phi) * tilt} ${cos(phi) * tilt} 0.0"/>
        <geometry><cylinder radius="0.006" length="${l}"/></geometry>
        <material name="rod"><color rgba="0.6 0.6 0.65 1"/></material>
      </visual>
    </link>
  </xacro:macro>

  <!-- the closed-loop declarations of limb n: actuator, spherical loop onto the platform -->
  <xacro:macro name="limb_loop" params="n phi">
    <pm:actuated joint="slider_${n}"/>
    <pm:loop name="sph_${n}" type="spherical">
      <pm:frame link="rod_${n}" xyz="${(ra - rb) * cos(phi)} ${(ra - rb) * sin(phi)} ${rise}"/>
      <pm:frame link="platform" xyz="${ra * cos(phi)} ${ra * sin(phi)} 0.0"/>
    </pm:loop>
  </xacro:macro>

  <link name="base">
    <xacro:inertial mass="10.0"/>
    <visual>
      <origin xyz="0.0 0.0 -0.005" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="${rb * 1.1}" length="0.01"/></geometry>
      <material name="base"><color rgba="0.35 0.35 0.4 0.35"/></material>
    </visual>
  </link>
  <link name="platform">
    <xacro:inertial mass="1.0"/>
    <visual>
      <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
      <geometry><cylinder radius="${ra}" length="0.01"/></geometry>
      <material name="platform"><color rgba="0.75 0.75 0.78 1"/></material>
    </visual>
  </link>
  <joint name="platform_joint" type="floating">
    <origin xyz="0.0 0.0 0.0" rpy="0.0 0.0 0.0"/>
    <parent link="base"/>
    <child link="platform"/>
  </joint>

  <xacro:limb n="1" phi="0.0" kind="pus"/>
  <xacro:limb n="2" phi="${pi / 2}" kind="prs"/>
  <xacro:limb n="3" phi="${pi}" kind="pus"/>
  <xacro:limb n="4" phi="${3 * pi / 2}" kind="prs"/>

  <pm:parallel_manipulator platform="platform" motion="TyTzRxRy" selection="y@(1,3); z@1; z@2; z@3">
    <xacro:limb_loop n="1" phi="0.0"/>
    <xacro:limb_loop n="2" phi="${pi / 2}"/>
    <xacro:limb_loop n="3" phi="${pi}"/>
    <xacro:limb_loop n="4" phi="${3 * pi / 2}"/>
    <pm:point name="B1" link="platform" xyz="${ra} 0.0 0.0"/>
    <pm:point name="B2" link="platform" xyz="0.0 ${ra} 0.0"/>
    <pm:point name="B3" link="platform" xyz="${-ra} 0.0 0.0"/>
    <pm:point name="B4" link="platform" xyz="0.0 ${-ra} 0.0"/>
    <pm:home x="0.0" y="0.0" z="${home_z}" rx="0.0" ry="0.0" rz="0.0">
      <pm:joint name="slider_1" value="${q_home}"/>
      <pm:joint name="slider_2" value="${q_home}"/>
      <pm:joint name="slider_3" value="${q_home}"/>
      <pm:joint name="slider_4" value="${q_home}"/>
    </pm:home>
  </pm:parallel_manipulator>
</robot>
