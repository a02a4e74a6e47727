<!-- The robot lure: a differential-drive carrier under the glass and a fish-shaped lure
     in the water, coupled by magnets. The coupling lives in the engine: a spatial
     tendon from the lure's magnet to the carrier's (a site at the lure's height, so the
     tendon is horizontal) pulled to zero length by a force-limited position actuator
     (a bounded radial spring-damper), and a fixed tendon on the two yaw joints driven
     the same way (a bounded torque). Numbers come from PhysicsParams (model.py). -->
<mujoco model="robot">
  <default>
    <default class="drive"><geom contype="1" conaffinity="1" type="sphere" rgba="0.1 0.1 0.1 1" group="3"/></default>
    <!-- The fluid medium is global (water). A body with no ellipsoid-model geom gets the
         inertia-box drag, and an ellipsoid geom gets added mass from its size even with
         zero coefficients; so each body of the carrier, which runs in air, holds one
         massless 0.1 mm "dry" ellipsoid: no drag and no added mass. -->
    <default class="dry"><geom type="sphere" size="0.0001" mass="0" contype="0" conaffinity="0"
      group="4" fluidshape="ellipsoid" fluidcoef="0 0 0 0 0"/></default>
  </default>
  <worldbody>
    <body name="carrier">
      <joint name="carrier_x" type="slide" axis="1 0 0"/>
      <joint name="carrier_y" type="slide" axis="0 1 0"/>
      <joint name="carrier_z" type="slide" axis="0 0 1"/>
      <joint name="carrier_yaw" type="hinge" axis="0 0 1"/>
      <geom name="chassis" type="box" contype="4" conaffinity="4" rgba="0.2 0.4 0.8 1" group="3"/>
      <geom name="caster_front" class="drive"/>
      <geom name="caster_back" class="drive"/>
      <geom name="dry_carrier" class="dry"/>
      <site name="magnet_carrier" size="0.004" group="3"/>
      <body name="wheel_left">
        <joint name="wheel_left" type="hinge" axis="0 1 0"/>
        <geom name="wheel_left" class="drive"/>
        <geom name="dry_wheel_left" class="dry"/>
      </body>
      <body name="wheel_right">
        <joint name="wheel_right" type="hinge" axis="0 1 0"/>
        <geom name="wheel_right" class="drive"/>
        <geom name="dry_wheel_right" class="dry"/>
      </body>
    </body>
    <body name="lure">
      <joint name="lure_x" type="slide" axis="1 0 0"/>
      <joint name="lure_y" type="slide" axis="0 1 0"/>
      <joint name="lure_yaw" type="hinge" axis="0 0 1"/>
      <geom name="lure_hull" type="capsule" contype="2" conaffinity="2" group="3"
            fluidshape="ellipsoid" rgba="1 0.4 0 1"/>
      <geom name="lure_skin" type="mesh" mesh="lure" contype="0" conaffinity="0"
            material="lure"/>
      <geom name="lure_eye" type="sphere" contype="0" conaffinity="0" rgba="0.05 0.05 0.05 1"/>
      <site name="magnet_lure" size="0.004" group="3"/>
    </body>
  </worldbody>
  <asset>
    <mesh name="lure" file="lure.stl"/>
    <material name="lure" rgba="0.95 0.35 0.05 1" specular="0.1"/>
  </asset>
  <tendon>
    <spatial name="magnet">
      <site site="magnet_lure"/>
      <site site="magnet_carrier"/>
    </spatial>
    <fixed name="yaw_lag">
      <joint joint="lure_yaw" coef="1"/>
      <joint joint="carrier_yaw" coef="-1"/>
    </fixed>
  </tendon>
  <actuator>
    <velocity name="wheel_left" joint="wheel_left"/>
    <velocity name="wheel_right" joint="wheel_right"/>
    <position name="magnet_pull" tendon="magnet"/>
    <position name="magnet_twist" tendon="yaw_lag"/>
  </actuator>
</mujoco>
