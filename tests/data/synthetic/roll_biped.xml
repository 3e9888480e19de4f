<!-- A made-up wheeled biped for the importer's tests (not a real robot): a hip roll joint to
     lock, knees that bend backward, rotor inertia, torque limits on the actuators, a mesh
     whose file is missing, and a floor that is not part of the robot. -->
<mujoco model="roll_biped">
  <compiler angle="radian" autolimits="true"/>
  <asset>
    <mesh name="shell" file="missing_shell.stl"/>
  </asset>
  <default>
    <joint damping="0.1" frictionloss="0.2" armature="0.01"/>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="5 5 0.1"/>
    <body name="base" pos="0 0 0.6">
      <freejoint name="root"/>
      <inertial pos="0.015 0 0.02" mass="12" diaginertia="0.1 0.05 0.12"/>
      <geom type="mesh" mesh="shell"/>
      <body name="left_roll_link" pos="0 0.09 0">
        <joint name="left_hip_roll" axis="1 0 0" range="-0.5 0.5"/>
        <inertial pos="0 0.05 0" mass="2" diaginertia="0.002 0.002 0.002"/>
        <body name="left_thigh" pos="0 0.14 0">
          <joint name="left_hip_pitch" axis="0 1 0" range="-1.9 3.4"/>
          <inertial pos="0 0 -0.02" mass="3" diaginertia="0.01 0.01 0.003"/>
          <body name="left_calf" pos="0 0 -0.2">
            <joint name="left_knee" axis="0 1 0" range="-2.67 -0.698"/>
            <inertial pos="0 0 -0.095" mass="0.6" diaginertia="0.003 0.003 0.0003"/>
            <body name="left_wheel_link" pos="0 0.05 -0.2">
              <joint name="left_wheel" axis="0 1 0"/>
              <inertial pos="0 0 0" mass="1.5" diaginertia="0.004 0.0069 0.004"/>
              <geom type="cylinder" size="0.0925 0.017" zaxis="0 1 0" mass="0"/>
            </body>
          </body>
        </body>
      </body>
      <body name="right_roll_link" pos="0 -0.09 0">
        <joint name="right_hip_roll" axis="1 0 0" range="-0.5 0.5"/>
        <inertial pos="0 -0.05 0" mass="2" diaginertia="0.002 0.002 0.002"/>
        <body name="right_thigh" pos="0 -0.14 0">
          <joint name="right_hip_pitch" axis="0 1 0" range="-1.9 3.4"/>
          <inertial pos="0 0 -0.02" mass="3" diaginertia="0.01 0.01 0.003"/>
          <body name="right_calf" pos="0 0 -0.2">
            <joint name="right_knee" axis="0 1 0" range="-2.67 -0.698"/>
            <inertial pos="0 0 -0.095" mass="0.6" diaginertia="0.003 0.003 0.0003"/>
            <body name="right_wheel_link" pos="0 -0.05 -0.2">
              <joint name="right_wheel" axis="0 1 0"/>
              <inertial pos="0 0 0" mass="1.5" diaginertia="0.004 0.0069 0.004"/>
              <geom type="cylinder" size="0.0925 0.017" zaxis="0 1 0" mass="0"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor joint="left_hip_pitch" ctrlrange="-60 60"/>
    <motor joint="left_knee" ctrlrange="-60 60"/>
    <motor joint="left_wheel" ctrlrange="-20 20"/>
    <motor joint="right_hip_pitch" ctrlrange="-60 60"/>
    <motor joint="right_knee" ctrlrange="-60 60"/>
    <motor joint="right_wheel" ctrlrange="-20 20"/>
  </actuator>
</mujoco>
