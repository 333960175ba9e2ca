<mujoco model="car-4ws scene">
  <include file="car-4ws.xml" />
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.6 0.6 0.6" />
  </visual>
  <asset>
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" width="512" height="512" />
    <material name="grid" texture="grid" reflectance="0.1" />
  </asset>
  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" material="grid" />
    <camera name="top" pos="0.8 0 12" />
    <light name="sun" pos="0 0 10" type="directional" />
  </worldbody>
  <contact>
    <pair geom1="floor" geom2="rear_left_tyre" name="rear_left_tyre_floor" friction="1 1 0 0 0" solref="0.002" solreffriction="0.0005 1" />
    <pair geom1="floor" geom2="rear_right_tyre" name="rear_right_tyre_floor" friction="1 1 0 0 0" solref="0.002" solreffriction="0.0005 1" />
    <pair geom1="floor" geom2="front_left_tyre" name="front_left_tyre_floor" friction="1 1 0 0 0" solref="0.002" solreffriction="0.0005 1" />
    <pair geom1="floor" geom2="front_right_tyre" name="front_right_tyre_floor" friction="1 1 0 0 0" solref="0.002" solreffriction="0.0005 1" />
  </contact>
</mujoco>
