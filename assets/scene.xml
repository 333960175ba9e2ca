<mujoco model="bicycle scene">
  <include file="bicycle.xml" />
  <visual>
    <headlight ambient="0.3 0.3 0.3" diffuse="0.6 0.6 0.6" />
  </visual>
  <asset>
    <texture type="skybox" colorspace="auto" name="sky" builtin="gradient" rgb1="0.6 0.75 0.9" rgb2="0.1 0.15 0.25" width="512" height="3072" />
    <texture type="2d" colorspace="auto" name="grid" builtin="checker" rgb1="0.2 0.3 0.4" rgb2="0.1 0.2 0.3" width="512" height="512" />
    <material name="grid" texture="grid" reflectance="0.1" />
  </asset>
  <worldbody>
    <geom name="floor" size="0 0 0.05" type="plane" conaffinity="2" material="grid" />
    <camera name="side" quat="0.773342 0.633989 0 0" pos="0.51 -4 1" />
    <light name="sun" pos="0 0 6" type="directional" />
  </worldbody>
  <contact>
    <pair geom1="floor" geom2="rear_tyre" name="rear_tyre_floor" friction="1.5 1.5 0 0 0" solref="0.002" solreffriction="0.0005 1" />
    <pair geom1="floor" geom2="front_tyre" name="front_tyre_floor" friction="1.5 1.5 0 0 0" solref="0.002" solreffriction="0.0005 1" />
  </contact>
</mujoco>
