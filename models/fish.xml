<!-- A replayed zebrafish: a dark fish-shaped mesh (generated with trimesh as fish.stl)
     that never collides and has no mass (it is posed, not simulated). Mocap bodies must be children of the world, so
     lure/physics/model.py attaches this model for its assets and defaults and adds one
     mocap body per replayed fish, with a geom of class "fish", to the root. -->
<mujoco model="fish">
  <asset>
    <mesh name="fish" file="fish.stl"/>
    <material name="fish" rgba="0.12 0.12 0.14 1" specular="0"/>
  </asset>
  <default>
    <default class="fish">
      <geom type="mesh" mesh="fish" material="fish" contype="0" conaffinity="0" mass="0"/>
    </default>
  </default>
</mujoco>
