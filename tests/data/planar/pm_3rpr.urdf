<?xml version="1.0"?>
<!-- A planar 3-RPR written by hand in the closed-loop URDF format (test data): revolute joints
     about z at the base and at the platform, actuated prismatic legs, rigid loops. Each limb
     transmits f_z, m_x, m_y: nine constraint wrenches spanning three dimensions, so the
     mechanism is over-constrained in 3D (motion TxTyRz). Base radius 0.5 m, platform radius
     0.2 m, the platform joints turned 40 deg from the base joints (not singular at home). -->
<robot name="pm_3rpr" xmlns:pm="https://github.com/pm-dhj/closed-loop-urdf">
  <link name="base"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="platform"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="platform_joint" type="floating"><parent link="base"/><child link="platform"/></joint>
  <link name="leg_1"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="slider_1"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="end_1"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="leg_2"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="slider_2"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="end_2"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="leg_3"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="slider_3"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <link name="end_3"><inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/><inertia ixx="1e-4" ixy="0" ixz="0" iyy="1e-4" iyz="0" izz="1e-4"/></inertial></link>
  <joint name="ra_1" type="revolute"><origin xyz="0.0 0.5 0.0" rpy="0.0 0.0 -1.9257970297557447"/><parent link="base"/><child link="leg_1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="p_1" type="prismatic"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="leg_1"/><child link="slider_1"/><axis xyz="1 0 0"/><limit lower="0" upper="2" effort="1" velocity="1"/></joint>
  <joint name="rb_1" type="revolute"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="slider_1"/><child link="end_1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="ra_2" type="revolute"><origin xyz="-0.433012701892219 -0.25 0.0" rpy="0.0 0.0 0.16859807263745058"/><parent link="base"/><child link="leg_2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="p_2" type="prismatic"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="leg_2"/><child link="slider_2"/><axis xyz="1 0 0"/><limit lower="0" upper="2" effort="1" velocity="1"/></joint>
  <joint name="rb_2" type="revolute"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="slider_2"/><child link="end_2"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="ra_3" type="revolute"><origin xyz="0.433012701892219 -0.25 0.0" rpy="0.0 0.0 2.262993175030646"/><parent link="base"/><child link="leg_3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <joint name="p_3" type="prismatic"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="leg_3"/><child link="slider_3"/><axis xyz="1 0 0"/><limit lower="0" upper="2" effort="1" velocity="1"/></joint>
  <joint name="rb_3" type="revolute"><origin xyz="0 0 0" rpy="0 0 0"/><parent link="slider_3"/><child link="end_3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  <pm:parallel_manipulator platform="platform" motion="TxTyRz" selection="x@1; y@2; x@3">
    <pm:actuated joint="p_1"/>
    <pm:loop name="weld_1" type="rigid">
      <pm:frame link="end_1"/>
      <pm:frame link="platform" xyz="-0.128557521937308 0.153208888623796 0.0" rpy="0.0 0.0 -1.9257970297557447"/>
    </pm:loop>
    <pm:actuated joint="p_2"/>
    <pm:loop name="weld_2" type="rigid">
      <pm:frame link="end_2"/>
      <pm:frame link="platform" xyz="-0.068404028665134 -0.187938524157182 0.0" rpy="0.0 0.0 0.16859807263745058"/>
    </pm:loop>
    <pm:actuated joint="p_3"/>
    <pm:loop name="weld_3" type="rigid">
      <pm:frame link="end_3"/>
      <pm:frame link="platform" xyz="0.196961550602442 0.034729635533386 0.0" rpy="0.0 0.0 2.262993175030646"/>
    </pm:loop>
    <pm:point name="B1" link="platform" xyz="-0.128557521937308 0.153208888623796 0.0"/>
    <pm:point name="B2" link="platform" xyz="-0.068404028665134 -0.187938524157182 0.0"/>
    <pm:point name="B3" link="platform" xyz="0.196961550602442 0.034729635533386 0.0"/>
    <pm:home x="0" y="0" z="0" rx="0" ry="0" rz="0">
      <pm:joint name="p_1" value="0.3698528239397455"/>
      <pm:joint name="p_2" value="0.3698528239397454"/>
      <pm:joint name="p_3" value="0.3698528239397455"/>
    </pm:home>
  </pm:parallel_manipulator>
</robot>
