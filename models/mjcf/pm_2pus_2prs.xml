<mujoco model="pm_2pus_2prs">
  <compiler angle="radian" autolimits="true"/>
  <worldbody>
    <body name="base" pos="0 0 0" quat="1 0 0 0">
      <inertial pos="0 0 0" mass="10" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
      <geom type="cylinder" size="0.495 0.005" pos="0 0 -0.005" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.35 0.35 0.4 0.35"/>
      <geom type="cylinder" size="0.008 0.687" pos="0.45 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.3 0.3 0.35 1"/>
      <geom type="cylinder" size="0.008 0.687" pos="0 0.45 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.3 0.3 0.35 1"/>
      <geom type="cylinder" size="0.008 0.687" pos="-0.45 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.3 0.3 0.35 1"/>
      <geom type="cylinder" size="0.008 0.687" pos="0 -0.45 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.3 0.3 0.35 1"/>
      <body name="platform" pos="0 0 0.15" quat="1 0 0 0">
        <joint name="platform_joint" type="free"/>
        <inertial pos="0 0 0" mass="1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
        <geom type="cylinder" size="0.2 0.005" pos="0 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.75 0.75 0.78 1"/>
        <geom type="sphere" size="0.015" pos="0.2 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.8 0.2 0.2 1"/>
        <geom type="sphere" size="0.015" pos="0 0.2 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.8 0.2 0.2 1"/>
        <geom type="sphere" size="0.015" pos="-0.2 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.8 0.2 0.2 1"/>
        <geom type="sphere" size="0.015" pos="0 -0.2 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.8 0.2 0.2 1"/>
      </body>
      <body name="carriage_1" pos="0.45 0 -0.489897648066" quat="1 0 0 0">
        <joint name="slider_1" type="slide" axis="0 0 1" ref="-0.489897648066" range="-1.00514764807 0.0253523519343"/>
        <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
        <geom type="box" size="0.02 0.02 0.015" pos="0 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.9 0.6 0.1 1"/>
        <body name="ucross_1" pos="0 0 0" quat="1 0 0 0">
          <joint name="u_1_x" type="hinge" axis="1 0 0" ref="0" range="-0.785398163397 0.785398163397"/>
          <inertial pos="0 0 0" mass="0.01" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
          <body name="rod_1" pos="0 0 0" quat="1 0 0 0">
            <joint name="u_1_y" type="hinge" axis="0 1 0" ref="0" range="-0.785398163397 0.785398163397"/>
            <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
            <geom type="cylinder" size="0.006 0.3435" pos="-0.125 0 0.319948824033" quat="0.982709932928 0 -0.185151796441 0" contype="0" conaffinity="0" mass="0" rgba="0.6 0.6 0.65 1"/>
          </body>
        </body>
      </body>
      <body name="carriage_2" pos="0 0.45 -0.489897648066" quat="1 0 0 0">
        <joint name="slider_2" type="slide" axis="0 0 1" ref="-0.489897648066" range="-1.00514764807 0.0253523519343"/>
        <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
        <geom type="box" size="0.02 0.02 0.015" pos="0 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.9 0.6 0.1 1"/>
        <body name="rod_2" pos="0 0 0" quat="1 0 0 0">
          <joint name="r_2" type="hinge" axis="1 0 0" ref="0" range="-0.785398163397 0.785398163397"/>
          <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
          <geom type="cylinder" size="0.006 0.3435" pos="0 -0.125 0.319948824033" quat="0.982709932928 0.185151796441 0 0" contype="0" conaffinity="0" mass="0" rgba="0.6 0.6 0.65 1"/>
        </body>
      </body>
      <body name="carriage_3" pos="-0.45 0 -0.489897648066" quat="1 0 0 0">
        <joint name="slider_3" type="slide" axis="0 0 1" ref="-0.489897648066" range="-1.00514764807 0.0253523519343"/>
        <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
        <geom type="box" size="0.02 0.02 0.015" pos="0 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.9 0.6 0.1 1"/>
        <body name="ucross_3" pos="0 0 0" quat="1 0 0 0">
          <joint name="u_3_x" type="hinge" axis="1 0 0" ref="0" range="-0.785398163397 0.785398163397"/>
          <inertial pos="0 0 0" mass="0.01" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
          <body name="rod_3" pos="0 0 0" quat="1 0 0 0">
            <joint name="u_3_y" type="hinge" axis="0 1 0" ref="0" range="-0.785398163397 0.785398163397"/>
            <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
            <geom type="cylinder" size="0.006 0.3435" pos="0.125 0 0.319948824033" quat="0.982709932928 0 0.185151796441 0" contype="0" conaffinity="0" mass="0" rgba="0.6 0.6 0.65 1"/>
          </body>
        </body>
      </body>
      <body name="carriage_4" pos="0 -0.45 -0.489897648066" quat="1 0 0 0">
        <joint name="slider_4" type="slide" axis="0 0 1" ref="-0.489897648066" range="-1.00514764807 0.0253523519343"/>
        <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
        <geom type="box" size="0.02 0.02 0.015" pos="0 0 0" quat="1 0 0 0" contype="0" conaffinity="0" mass="0" rgba="0.9 0.6 0.1 1"/>
        <body name="rod_4" pos="0 0 0" quat="1 0 0 0">
          <joint name="r_4" type="hinge" axis="1 0 0" ref="0" range="-0.785398163397 0.785398163397"/>
          <inertial pos="0 0 0" mass="0.1" fullinertia="0.0001 0.0001 0.0001 0 0 0"/>
          <geom type="cylinder" size="0.006 0.3435" pos="0 0.125 0.319948824033" quat="0.982709932928 -0.185151796441 0 0" contype="0" conaffinity="0" mass="0" rgba="0.6 0.6 0.65 1"/>
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="sph_1" body1="rod_1" body2="platform" anchor="-0.25 0 0.639897648066"/>
    <connect name="sph_2" body1="rod_2" body2="platform" anchor="0 -0.25 0.639897648066"/>
    <connect name="sph_3" body1="rod_3" body2="platform" anchor="0.25 0 0.639897648066"/>
    <connect name="sph_4" body1="rod_4" body2="platform" anchor="0 0.25 0.639897648066"/>
  </equality>
  <actuator>
    <position name="act_slider_1" joint="slider_1"/>
    <position name="act_slider_2" joint="slider_2"/>
    <position name="act_slider_3" joint="slider_3"/>
    <position name="act_slider_4" joint="slider_4"/>
  </actuator>
  <custom>
    <text name="pm:platform" data="platform"/>
    <text name="pm:motion" data="TyTzRxRy"/>
    <text name="pm:selection" data="y@(1,3); z@1; z@2; z@3"/>
    <numeric name="pm:point:B1" data="0.2 0 0"/>
    <numeric name="pm:point:B2" data="0 0.2 0"/>
    <numeric name="pm:point:B3" data="-0.2 0 0"/>
    <numeric name="pm:point:B4" data="0 -0.2 0"/>
    <numeric name="pm:home" data="0 0 0.15 0 0 0"/>
  </custom>
</mujoco>
