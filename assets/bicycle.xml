<mujoco model="bicycle">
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
    <default class="frame">
      <geom contype="2" group="2" rgba="0.25 0.3 0.35 1" />
    </default>
  </default>
  <worldbody>
    <body name="rear_frame" pos="0 0 0.3">
      <inertial pos="0.3 0 0.6000000000000001" mass="85" fullinertia="9.2 11 2.8 0 -2.4 0" />
      <joint name="rear_frame" type="free" />
      <geom name="chain_stay" class="frame" size="0.015 0.1785" pos="0.1785 0 0" quat="0.707107 0 -0.707107 0" type="capsule" />
      <geom name="seat_stay" class="frame" size="0.015 0.286081" pos="0.1557 0 0.24" quat="0.283794 0 -0.958885 0" type="capsule" />
      <geom name="seat_tube" class="frame" size="0.015 0.241081" pos="0.3342 0 0.24" quat="0.0473402 0 0.998879 0" type="capsule" />
      <geom name="down_tube" class="frame" size="0.015 0.323996" pos="0.680975 0 -0.00373172" quat="0.711167 0 -0.703023 0" type="capsule" />
      <geom name="top_tube" class="frame" size="0.015 0.316969" pos="0.611822 0 0.378927" quat="0.812057 0 -0.583578 0" type="capsule" />
      <geom name="rider" class="frame" size="0.18 0.2 0.4" pos="0.3 0 0.6" type="ellipsoid" rgba="0.8 0.5 0.3 0.35" />
      <camera name="track" quat="0.755334 0.580034 -0.185769 -0.241913" pos="-2.5 -3.5 1.2" mode="trackcom" />
      <body name="rear_wheel" pos="0 0 0">
        <inertial pos="0 0 0" mass="2" diaginertia="0.0603 0.12 0.0603" />
        <joint name="rear_wheel" axis="0 1 0" pos="0 0 0" />
        <geom name="rear_tyre" class="tyre" size="0.3 0.001 0.3" />
      </body>
      <body name="front_frame" pos="1.02 0 0.04999999999999999">
        <inertial pos="-0.12 0 0.35" mass="4" fullinertia="0.05892 0.06 0.00708 0 0.00756 0" />
        <joint name="steer" pos="-0.030501739376184833 0 -0.00991061589268527" axis="0.3090169943749474 0 -0.9510565162951535" />
        <geom name="fork" class="frame" size="0.015 0.126024" pos="-0.053878 0 0.113927" quat="0.219083 0 0.975706 0" type="capsule" />
        <geom name="handlebar" class="frame" size="0.012 0.25" pos="-0.107756 0 0.227854" quat="0.707107 -0.707107 0 0" type="capsule" />
        <body name="front_wheel" pos="0 0 0">
          <inertial pos="0 0 0" mass="3" diaginertia="0.1405 0.28 0.1405" />
          <joint name="front_wheel" axis="0 1 0" pos="0 0 0" />
          <geom name="front_tyre" class="tyre" size="0.35 0.001 0.35" />
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <general name="pedal" joint="rear_wheel" ctrlrange="-50 50" ctrllimited="true" />
    <general name="steer" joint="steer" ctrlrange="-20 20" ctrllimited="true" />
  </actuator>
</mujoco>
