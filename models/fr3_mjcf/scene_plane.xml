<!-- franka-sim scene (FR3_MJCF): the FR3 with the tool and a table whose top is the plane of
     scenarios/robot/fr3_plane.toml (z = 0.396 m, 1 cm below the tool at q0). -->
<mujoco model="fr3_plane">
  <include file="fr3.xml"/>
  <worldbody>
    <!-- top at z = 0.30 + 0.096 = 0.396 m; 0.6 × 0.8 m around the path (x 0.36–0.56 m) -->
    <body name="surface" pos="0.46 0 0.30">
      <geom name="surface" condim="1" type="box" size="0.3 0.4 0.096" rgba="0.6 0.5 0.4 1"/>
    </body>
  </worldbody>
</mujoco>
