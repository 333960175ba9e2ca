<mujoco model="unmanned bicycle">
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
    <body name="rear_frame" pos="0 0 0.339954958444">
      <inertial pos="0.312073833522 0 0.18589979325400002" mass="9.18" fullinertia="0.499733285449 1.11746960046 0.73927170227 0 0.0148407505732 0" />
      <joint name="rear_frame" type="free" />
      <geom name="chain_stay" class="frame" size="0.015 0.192675" pos="0.192675 0 0" quat="0.707107 0 -0.707107 0" type="capsule" />
      <geom name="seat_stay" class="frame" size="0.015 0.179492" pos="0.163365 0 0.0743599" quat="0.541165 0 -0.840916 0" type="capsule" />
      <geom name="seat_tube" class="frame" size="0.015 0.0799281" pos="0.35604 0 0.0743599" quat="0.186634 0 0.982429 0" type="capsule" />
      <geom name="down_tube" class="frame" size="0.015 0.347087" pos="0.731129 0 -0.0301051" quat="0.737135 0 -0.675745 0" type="capsule" />
      <geom name="top_tube" class="frame" size="0.015 0.323297" pos="0.648063 0 0.184292" quat="0.667072 0 -0.744993 0" type="capsule" />
      <geom name="rider" class="frame" size="0.18 0.2 0.4" pos="0.312074 0 0.1859" type="ellipsoid" rgba="0.8 0.5 0.3 0.35" />
      <camera name="track" quat="0.755334 0.580034 -0.185769 -0.241913" pos="-2.5 -3.5 1.2" mode="trackcom" />
      <body name="rear_wheel" pos="0 0 0">
        <inertial pos="0 0 0" mass="3.96" diaginertia="0.0966455697105 0.143776919744 0.0966455697105" />
        <joint name="rear_wheel" axis="0 1 0" pos="0 0 0" />
        <geom name="rear_tyre" class="tyre" size="0.339954958444 0.001 0.339954958444" />
      </body>
      <body name="front_frame" pos="1.101 0 0.0025954498410000193">
        <inertial pos="-0.194430438749 0 0.460284596306" mass="4.57" fullinertia="0.3840330428 0.363142461888 0.166357442859 0 0.0777986089409 0" />
        <joint name="steer" pos="-0.042011119192296276 0 -0.016126557729517876" axis="0.3583679495454784 0 -0.9335804264971334" />
        <geom name="fork" class="frame" size="0.015 0.127009" pos="-0.0658016 0 0.108634" quat="0.268953 0 0.963153 0" type="capsule" />
        <geom name="handlebar" class="frame" size="0.012 0.25" pos="-0.131603 0 0.217269" quat="0.707107 -0.707107 0 0" type="capsule" />
        <body name="front_wheel" pos="0 0 0">
          <inertial pos="0 0 0" mass="3.545" diaginertia="0.0954028662773 0.165623459942 0.0954028662773" />
          <joint name="front_wheel" axis="0 1 0" pos="0 0 0" />
          <geom name="front_tyre" class="tyre" size="0.342550408285 0.001 0.342550408285" />
        </body>
      </body>
      <body name="branch1_lower" pos="0.55 0.15 0.46004504155600007">
        <inertial pos="0 -0.0175 0.06" mass="0.35" fullinertia="0.0004683291666666666 0.00043358783999999993 5.9941326666666686e-05 0 0 0.00011911311999999999" />
        <joint name="psi1" range="-0.7853981633974483 0.7853981633974483" axis="-1 0 0" pos="0 0 0" />
        <geom name="branch1_lower_bar" class="frame" size="0.012 0.0625" pos="0 -0.0175 0.06" quat="0.141421 -0.989949 0 0" type="capsule" />
        <body name="branch1_upper" pos="0 0 0">
          <inertial pos="0 -0.052500000000000005 0.18" mass="0.3" fullinertia="0.00040142499999999996 0.00037164671999999994 5.137828e-05 0 0 0.00010209696" />
          <joint name="delta1" type="slide" range="-0.1 0.1" axis="0 -0.28 0.96" pos="0 0 0" />
          <geom name="branch1_upper_bar" class="frame" size="0.0096 0.0625" pos="0 -0.0525 0.18" quat="0.141421 -0.989949 0 0" type="capsule" />
          <body name="platform" pos="0 -0.07 0.24">
            <inertial pos="0 -0.08 0" mass="0.6" diaginertia="0.00128 5.8599999999999995e-05 0.00128" />
            <joint name="platform_hinge" axis="1 0 0" pos="0 0 0" />
            <geom name="platform_plate" class="frame" size="0.012 0.08" pos="0 -0.08 0" quat="0.707107 -0.707107 0 0" type="capsule" />
            <body name="load" pos="0 -0.08 0.12">
              <inertial pos="0 0 0" mass="15" diaginertia="0.144 0.144 0.144" />
              <geom name="load_box" class="frame" size="0.12 0.12 0.12" type="box" rgba="0.8 0.4 0.1 1" />
            </body>
          </body>
        </body>
      </body>
      <body name="branch2_lower" pos="0.55 -0.15 0.46004504155600007">
        <inertial pos="0 0.0175 0.06" mass="0.35" fullinertia="0.0004683291666666666 0.00043358783999999993 5.9941326666666686e-05 0 0 -0.00011911311999999999" />
        <joint name="psi2" range="-0.7853981633974483 0.7853981633974483" axis="1 0 0" pos="0 0 0" />
        <geom name="branch2_lower_bar" class="frame" size="0.012 0.0625" pos="0 0.0175 0.06" quat="0.141421 0.989949 0 0" type="capsule" />
        <body name="branch2_upper" pos="0 0 0">
          <inertial pos="0 0.052500000000000005 0.18" mass="0.3" fullinertia="0.00040142499999999996 0.00037164671999999994 5.137828e-05 0 0 -0.00010209696" />
          <joint name="delta2" type="slide" range="-0.1 0.1" axis="0 0.28 0.96" pos="0 0 0" />
          <geom name="branch2_upper_bar" class="frame" size="0.0096 0.0625" pos="0 0.0525 0.18" quat="0.141421 0.989949 0 0" type="capsule" />
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
    <connect name="loop_closure" body1="platform" body2="branch2_upper" anchor="0 -0.16 0" solref="0.0005" solimp="0.99 0.999" />
  </equality>
  <actuator>
    <general name="pedal" joint="rear_wheel" ctrlrange="-50 50" ctrllimited="true" />
    <general name="steer" joint="steer" ctrlrange="-20 20" ctrllimited="true" />
    <general name="tau_psi1" joint="psi1" ctrlrange="-40 40" ctrllimited="true" />
    <general name="tau_psi2" joint="psi2" ctrlrange="-40 40" ctrllimited="true" />
    <general name="force_delta1" joint="delta1" ctrlrange="-1500 1500" ctrllimited="true" />
    <general name="force_delta2" joint="delta2" ctrlrange="-1500 1500" ctrllimited="true" />
  </actuator>
</mujoco>
