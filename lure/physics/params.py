"""Every physical parameter of the MuJoCo simulation, in one place, SI units.

Sources: the tank is the paper's (1000 x 1000 x 100 mm, 15 FPS camera of 500 x 500 px);
the lure is the 7.5 cm fish-shaped lure of the FishBot/RiBot system (Bonnet et al.,
IJARS 2017), moved by a miniature differential-drive robot under the aquarium through
magnets. Where the literature gives no number the value is chosen from first principles
and the reason is given beside it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import Any

FPS = 15.0
SUBSTEPS = 16  # physics steps per camera frame: timestep 4.17 ms


@dataclass(frozen=True)
class PhysicsParams:
    # -- simulation --------------------------------------------------------
    substeps: int = SUBSTEPS  # 1/(15*16) s: magnet spring omega_n ~ 77 rad/s, omega_n dt = 0.32
    contact_timeconst: float = 0.01  # s, wheel-table contact stiffness (>= 2 timesteps)
    solver_iterations: int = 20  # few contacts; converges in < 10 iterations in practice
    # -- tank (paper) --------------------------------------------------------
    tank_size: float = 1.0  # m, inner side of the square aquarium
    tank_height: float = 0.10  # m
    wall_thickness: float = 0.01  # m, plexiglass
    floor_thickness: float = 0.005  # m, glass the magnets act through
    water_depth: float = 0.06  # m, zebrafish tanks are filled to a few centimetres
    water_density: float = 1000.0  # kg/m^3
    # -- carrier robot under the tank ---------------------------------------
    carrier_gap: float = 0.005  # m, air gap between carrier top and glass
    carrier_size: tuple[float, float, float] = (0.05, 0.04, 0.02)  # m, miniature robot body
    carrier_mass: float = 0.08  # kg, body + battery + magnet of a ~5 cm robot
    wheel_radius: float = 0.01  # m
    wheel_base: float = 0.036  # m, distance between the driven wheels
    wheel_mass: float = 0.004  # kg
    wheel_friction: float = 1.0  # rubber tyre on the table: mu ~ 1
    ground_friction: float = 0.02  # the table; low so the two casters slide
    motor_kv: float = 0.002  # N m s/rad, wheel velocity-servo gain
    motor_torque: float = 0.012  # N m, torque limit (small DC gear motor)
    motor_max_speed: float = 60.0  # rad/s, 0.6 m/s at the rim: above the fish's 0.43 m/s
    # -- lure in the water ---------------------------------------------------
    lure_length: float = 0.075  # m (Bonnet et al. 2017)
    lure_radius: float = 0.006  # m, half the body height of the collision capsule
    lure_mass: float = 0.010  # kg, a 7.5 cm plastic lure holding a magnet, about neutral
    lure_height: float = 0.012  # m above the glass: the lure glides on the tank bottom
    lure_drag: float = 0.3  # scale of MuJoCo's ellipsoid fluid coefficients: 0.3 gives
    # 0.01 N at 0.4 m/s, Cd*A = 1.2e-4 m^2 for a streamlined 12 mm-thick body
    # -- magnetic coupling -----------------------------------------------------
    coupling_stiffness: float = 60.0  # N/m: omega_n = sqrt(k/m) ~ 77 rad/s, lags < 1 cm
    coupling_damping: float = 0.9  # N s/m: damping ratio ~ 0.6 with the lure mass
    coupling_force: float = 0.04  # N, horizontal pull limit: 4 m/s^2 on the 10 g lure at
    # rest, 3 at top speed, the top of fish accelerations (0.2 m/s per frame); the carrier
    # can accelerate at ~5 m/s^2, so a harsher command makes the lure lag
    coupling_torque_stiffness: float = 0.02  # N m/rad
    coupling_torque_damping: float = 4e-4  # N m s/rad
    coupling_torque: float = 2.5e-3  # N m, yaw torque limit (~ 500 rad/s^2 on the lure)
    coupling_radius: float = 0.03  # m, beyond this the lure counts as decoupled

    @property
    def timestep(self) -> float:
        return 1.0 / (FPS * self.substeps)

    def with_(self, **changes: Any) -> PhysicsParams:
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)
