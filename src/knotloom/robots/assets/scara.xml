<!-- knotloom: a 4-DOF SCARA of the Adept Cobra s600 class, written from its published
     kinematics (metres, radians where no unit is given; angles below in degrees).
     J1 shoulder about z, link 325 mm, +-105 deg, 386 deg/s;
     J2 elbow about z, link 275 mm, +-150 deg, 720 deg/s: the datasheet's J2 range is quoted as
        +-157.5 deg, which we could not confirm, so the conservative +-150 deg is used;
     J3 quill along z, 210 mm stroke, 1100 mm/s; J4 wrist roll, +-360 deg, 1200 deg/s.
     The shoulder is 387 mm above the base mount; the tool site "tool" lies between the finger pads,
     8 mm above the fingertips (so a cord on the table is held low in the pads), its z axis pointing down: it spans z = 205 mm (J3 = 0) to -5 mm (J3 = -210 mm) above the mount.
     A parallel gripper: two slide fingers, 0 (4 mm apart) to 20 mm each; closed on the cord at
     0.5 mm (5 mm apart on the 4 mm cord, as the Panda's), open for a grasp 4 mm beyond that
     (knotloom.robots.scara.SCARA.open_margin_mm). Printed fingers 4 mm thick with pads 8 mm wide
     and 70 mm long (8 mm past the tool): slim enough to come down on a cord 10 mm from a rod
     (7_1's re-grasp beside rod12 and support13). -->
<mujoco model="scara">
  <compiler angle="degree" autolimits="true"/>
  <default>
    <joint damping="1" armature="0.01"/>
    <geom contype="1" conaffinity="1" rgba="0.85 0.85 0.88 1"/>
    <position kp="2000" kv="100"/>
  </default>
  <worldbody>
    <body name="base">
      <geom name="base_col" type="cylinder" size="0.08 0.18" pos="0 0 0.18"/>
      <body name="link1" pos="0 0 0.387">
        <joint name="j1" type="hinge" axis="0 0 1" range="-105 105"/>
        <inertial pos="0.16 0 0" mass="6" diaginertia="0.02 0.2 0.2"/>
        <geom name="link1_col" type="capsule" fromto="0 0 0 0.325 0 0" size="0.05"/>
        <body name="link2" pos="0.325 0 0">
          <joint name="j2" type="hinge" axis="0 0 1" range="-150 150"/>
          <inertial pos="0.14 0 0" mass="3" diaginertia="0.01 0.06 0.06"/>
          <geom name="link2_col" type="capsule" fromto="0 0 0.07 0.275 0 0.07" size="0.04"/>
          <body name="quill" pos="0.275 0 0">
            <joint name="j3" type="slide" axis="0 0 1" range="-0.21 0"/>
            <inertial pos="0 0 0" mass="0.8" diaginertia="0.005 0.005 0.0005"/>
            <geom name="quill_col" type="capsule" fromto="0 0 0.12 0 0 -0.06" size="0.012"/>
            <body name="wrist" pos="0 0 -0.08">
              <joint name="j4" type="hinge" axis="0 0 1" range="-360 360"/>
              <inertial pos="0 0 -0.03" mass="0.4" diaginertia="0.0004 0.0004 0.0002"/>
              <geom name="wrist_col" type="cylinder" size="0.025 0.02" pos="0 0 0"/>
              <geom name="palm_col" type="box" size="0.03 0.012 0.01" pos="0 0 -0.03"/>
              <body name="finger1" pos="0.004 0 -0.075">
                <joint name="finger1" type="slide" axis="1 0 0" range="0 0.02" damping="5"/>
                <inertial pos="0 0 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
                <geom name="finger1_col" type="box" size="0.002 0.004 0.035" friction="1.5 0.01 0.001"/>
              </body>
              <body name="finger2" pos="-0.004 0 -0.075">
                <joint name="finger2" type="slide" axis="-1 0 0" range="0 0.02" damping="5"/>
                <inertial pos="0 0 0" mass="0.02" diaginertia="1e-6 1e-6 1e-6"/>
                <geom name="finger2_col" type="box" size="0.002 0.004 0.035" friction="1.5 0.01 0.001"/>
              </body>
              <site name="tool" pos="0 0 -0.102" euler="180 0 0" size="0.004"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <contact>
    <exclude body1="base" body2="link1"/>
    <exclude body1="finger1" body2="finger2"/>
    <exclude body1="wrist" body2="finger1"/>
    <exclude body1="wrist" body2="finger2"/>
  </contact>
  <equality>
    <joint name="fingers" joint1="finger2" joint2="finger1" polycoef="0 1 0 0 0"/>
  </equality>
  <actuator>
    <position name="j1" joint="j1" ctrlrange="-105 105"/>
    <position name="j2" joint="j2" ctrlrange="-150 150"/>
    <position name="j3" joint="j3" ctrlrange="-0.21 0" kp="5000"/>
    <position name="j4" joint="j4" ctrlrange="-360 360" kp="200" kv="5"/>
    <position name="gripper" joint="finger1" ctrlrange="0 0.02" kp="200" kv="5"/>
  </actuator>
</mujoco>
