<mujoco model="articulated">
  <compiler angle="radian" inertiafromgeom="false" />
  <option timestep="0.00025" impratio="100" tolerance="1e-10" integrator="implicitfast" cone="elliptic" iterations="50" gravity="0 0 -9.81" />
  <default>
    <geom contype="0" conaffinity="0" />
    <default class="visual">
      <geom group="2" rgba="0.25 0.3 0.35 1" />
    </default>
    <default class="tyre">
      <geom type="ellipsoid" group="1" rgba="0.1 0.1 0.1 1" />
    </default>
  </default>
  <worldbody>
    <body name="chassis" pos="0 0 0.2">
      <inertial pos="0.4 0 0.14999999999999997" mass="100" diaginertia="10.833333333333336 12.75 22.08333333333334" />
      <joint name="chassis" type="free" />
      <geom name="chassis_body" class="visual" size="0.7 0.5499999999999999 0.05" pos="0.5 0 0.14999999999999997" type="box" rgba="0.55 0.6 0.7 0.6" />
      <camera name="track" quat="0.821587 0.474336 -0.158112 -0.273862" pos="-3 -4 2.5" mode="trackcom" />
      <body name="rear_left_wheel" pos="0 0.6 0">
        <inertial pos="0 0 0" mass="4" diaginertia="0.042133333333333335 0.08000000000000002 0.042133333333333335" />
        <joint name="rear_left_spin" axis="0 1 0" pos="0 0 0" />
        <geom name="rear_left_tyre" class="tyre" size="0.2 0.001 0.2" />
        <geom name="rear_left_rim" class="visual" size="0.196" type="cylinder" rgba="0.2 0.2 0.2 0.5" fromto="0 -0.04 0 0 0.04 0" />
        <geom name="rear_left_spoke" class="visual" size="0.18000000000000002 0.0228 0.02" type="box" rgba="0.9 0.6 0.2 1" />
      </body>
      <body name="rear_right_wheel" pos="0 -0.6 0">
        <inertial pos="0 0 0" mass="4" diaginertia="0.042133333333333335 0.08000000000000002 0.042133333333333335" />
        <joint name="rear_right_spin" axis="0 1 0" pos="0 0 0" />
        <geom name="rear_right_tyre" class="tyre" size="0.2 0.001 0.2" />
        <geom name="rear_right_rim" class="visual" size="0.196" type="cylinder" rgba="0.2 0.2 0.2 0.5" fromto="0 -0.04 0 0 0.04 0" />
        <geom name="rear_right_spoke" class="visual" size="0.18000000000000002 0.0228 0.02" type="box" rgba="0.9 0.6 0.2 1" />
      </body>
      <body name="front_unit" pos="1 0 0">
        <inertial pos="0.6000000000000001 0 0.14999999999999997" mass="100" diaginertia="10.833333333333336 12.75 22.08333333333334" />
        <joint name="articulation" axis="0 0 -1" pos="0 0 0" />
        <geom name="front_unit_body" class="visual" size="0.6 0.5499999999999999 0.05" pos="0.6 0 0.14999999999999997" type="box" rgba="0.55 0.6 0.7 0.6" />
        <body name="front_left_wheel" pos="1 0.6 0">
          <inertial pos="0 0 0" mass="4" diaginertia="0.042133333333333335 0.08000000000000002 0.042133333333333335" />
          <joint name="front_left_spin" axis="0 1 0" pos="0 0 0" />
          <geom name="front_left_tyre" class="tyre" size="0.2 0.001 0.2" />
          <geom name="front_left_rim" class="visual" size="0.196" type="cylinder" rgba="0.2 0.2 0.2 0.5" fromto="0 -0.04 0 0 0.04 0" />
          <geom name="front_left_spoke" class="visual" size="0.18000000000000002 0.0228 0.02" type="box" rgba="0.9 0.6 0.2 1" />
        </body>
        <body name="front_right_wheel" pos="1 -0.6 0">
          <inertial pos="0 0 0" mass="4" diaginertia="0.042133333333333335 0.08000000000000002 0.042133333333333335" />
          <joint name="front_right_spin" axis="0 1 0" pos="0 0 0" />
          <geom name="front_right_tyre" class="tyre" size="0.2 0.001 0.2" />
          <geom name="front_right_rim" class="visual" size="0.196" type="cylinder" rgba="0.2 0.2 0.2 0.5" fromto="0 -0.04 0 0 0.04 0" />
          <geom name="front_right_spoke" class="visual" size="0.18000000000000002 0.0228 0.02" type="box" rgba="0.9 0.6 0.2 1" />
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="articulation" joint="articulation" ctrlrange="-1.5707963267948966 1.5707963267948966" ctrllimited="true" biastype="affine" gainprm="2761904" biasprm="0 -2761904 -27619.04" />
    <general name="rear_left_drive" joint="rear_left_spin" ctrlrange="-200 200" ctrllimited="true" />
    <general name="rear_right_drive" joint="rear_right_spin" ctrlrange="-200 200" ctrllimited="true" />
  </actuator>
</mujoco>
