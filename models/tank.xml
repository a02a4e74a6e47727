<!-- The paper's aquarium: glass floor, four plexiglass walls, water, overhead camera,
     and the table the carrier robot drives on under the tank. Sizes, masses, gains and
     friction are set from lure.physics.params.PhysicsParams by lure/physics/model.py;
     this file holds the structure, names, collision groups and looks. -->
<mujoco model="tank">
  <compiler angle="radian" autolimits="true"/>
  <option integrator="implicitfast" cone="elliptic" viscosity="0"/>
  <visual>
    <global offwidth="500" offheight="500" fovy="53.130102354"/>
    <headlight ambient="0.75 0.75 0.75" diffuse="0.3 0.3 0.3" specular="0 0 0"/>
    <quality shadowsize="0" offsamples="0"/>
    <rgba haze="1 1 1 1"/>
    <map znear="0.01" zfar="5"/>
  </visual>
  <default>
    <!-- contype/conaffinity bits: 1 wheels-table, 2 lure-tank walls, 4 carrier-fence -->
    <default class="tank_wall"><geom type="box" contype="2" conaffinity="2" rgba="0.93 0.93 0.93 1"/></default>
    <default class="fence"><geom type="box" contype="4" conaffinity="4" rgba="0.5 0.5 0.5 1" group="3"/></default>
    <default class="look"><geom contype="0" conaffinity="0"/></default>
  </default>
  <worldbody>
    <camera name="overhead" mode="fixed"/>
    <geom name="floor" class="look" type="box" rgba="1 1 1 1"/>
    <geom name="wall_west" class="tank_wall"/>
    <geom name="wall_east" class="tank_wall"/>
    <geom name="wall_south" class="tank_wall"/>
    <geom name="wall_north" class="tank_wall"/>
    <geom name="water" class="look" type="box" rgba="0.85 0.92 1 0.12" group="2"/>
    <geom name="table" type="plane" contype="1" conaffinity="1" rgba="0.3 0.3 0.3 1" group="3"/>
    <geom name="fence_west" class="fence"/>
    <geom name="fence_east" class="fence"/>
    <geom name="fence_south" class="fence"/>
    <geom name="fence_north" class="fence"/>
  </worldbody>
</mujoco>
