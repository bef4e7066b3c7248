<!-- franka-sim scene (FR3_MJCF): the FR3 with the tool and the horizontal cylinder of
     scenarios/robot/fr3_cylinder.toml (r = 0.15 m, axis along world y through
     (0.46348, 0, 0.246) m: its top line 1 cm below the tool at q0). -->
<mujoco model="fr3_cylinder">
  <include file="fr3.xml"/>
  <worldbody>
    <body name="surface" pos="0.46348 0 0.246" euler="1.5707963267948966 0 0">
      <geom name="surface" condim="1" type="cylinder" size="0.15 0.3" rgba="0.6 0.5 0.4 1"/>
    </body>
  </worldbody>
</mujoco>
