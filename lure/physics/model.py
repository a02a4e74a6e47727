"""The MJCF model, composed with dm_control.mjcf from ``models/`` and compiled once per
configuration (arena, number of replayed fish, parameters).

Frame: world x, y are the arena's coordinates in metres (z up, the glass floor's top at
z = 0), so a lure position is directly a tracking position.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import mujoco
from dm_control import mjcf

from ..arena import RingArena, SquareArena
from .meshes import fish_stl
from .params import PhysicsParams

MODELS = Path(__file__).resolve().parents[2] / "models"
FISH_LENGTH = 0.035  # m, adult zebrafish
RING_SEGMENTS = 72  # boxes approximating the corridor's outer wall


def _tank(root: mjcf.RootElement, p: PhysicsParams, arena: SquareArena | RingArena) -> None:
    s, h, t, f = p.tank_size, p.tank_height, p.wall_thickness, p.floor_thickness
    c = s / 2
    wb = root.worldbody
    root.option.timestep = p.timestep
    root.option.iterations = p.solver_iterations
    root.option.density = p.water_density
    cam = wb.camera["overhead"]
    cam.pos = [c, c, 1.0]
    cam.fovy = math.degrees(2 * math.atan(c / 1.0))  # the camera sees exactly the tank
    wb.geom["floor"].set_attributes(pos=[c, c, -f / 2], size=[c, c, f / 2])
    for name, pos, size in [("west", [-t / 2, c, h / 2], [t / 2, c + t, h / 2]),
                            ("east", [s + t / 2, c, h / 2], [t / 2, c + t, h / 2]),
                            ("south", [c, -t / 2, h / 2], [c, t / 2, h / 2]),
                            ("north", [c, s + t / 2, h / 2], [c, t / 2, h / 2])]:
        wb.geom[f"wall_{name}"].set_attributes(pos=pos, size=size)
    wb.geom["water"].set_attributes(pos=[c, c, p.water_depth / 2], size=[c, c, p.water_depth / 2])
    z_table = _carrier_z(p) - p.carrier_size[2] / 2 - p.wheel_radius
    wb.geom["table"].set_attributes(pos=[c, c, z_table], size=[s, s, 0.1],
                                    friction=[p.ground_friction, 0.005, 0.0001])
    zf, hf = z_table + 0.02, 0.02
    for name, pos, size in [("west", [-t, c, zf], [t, c + 2 * t, hf]),
                            ("east", [s + t, c, zf], [t, c + 2 * t, hf]),
                            ("south", [c, -t, zf], [c, t, hf]),
                            ("north", [c, s + t, zf], [c, t, hf])]:
        wb.geom[f"fence_{name}"].set_attributes(pos=pos, size=size)
    if isinstance(arena, RingArena):
        _ring(root, arena, p)


def _ring(root: mjcf.RootElement, ring: RingArena, p: PhysicsParams) -> None:
    """The papaspyros2019 corridor insert: an inner pillar and a polygonal outer wall."""
    cx, cy = ring.centre
    h, t = p.tank_height / 2, p.wall_thickness / 2
    wb = root.worldbody
    wb.add("geom", name="ring_inner", dclass=root.default.default["tank_wall"], type="cylinder",
           pos=[cx, cy, h], size=[ring.r_inner, h])
    half = ring.r_outer * math.tan(math.pi / RING_SEGMENTS) * 1.05
    for k in range(RING_SEGMENTS):
        a = 2 * math.pi * k / RING_SEGMENTS
        r = ring.r_outer + t
        wb.add("geom", name=f"ring_outer_{k}", dclass=root.default.default["tank_wall"],
               pos=[cx + r * math.cos(a), cy + r * math.sin(a), h], size=[t, half, h],
               euler=[0, 0, a])


def _carrier_z(p: PhysicsParams) -> float:
    """Height of the carrier's centre: under the glass with an air gap."""
    return -p.floor_thickness - p.carrier_gap - p.carrier_size[2] / 2


def _robot(p: PhysicsParams) -> mjcf.RootElement:
    robot = mjcf.from_path(str(MODELS / "robot.xml"),
                           assets={"lure.stl": fish_stl(p.lure_length)})
    lx, ly, lz = (v / 2 for v in p.carrier_size)
    chassis = robot.worldbody.body["carrier"]
    chassis.pos = [0, 0, _carrier_z(p)]
    robot.find("geom", "chassis").set_attributes(size=[lx, ly, lz], mass=p.carrier_mass)
    r = p.wheel_radius
    for name, x in [("caster_front", 0.8 * lx), ("caster_back", -0.8 * lx)]:
        robot.find("geom", name).set_attributes(pos=[x, 0, -lz], size=[r], mass=1e-3,
                                                friction=[0.0, 0.005, 0.0001],
                                                solref=[p.contact_timeconst, 1])
    for side, y in [("left", p.wheel_base / 2), ("right", -p.wheel_base / 2)]:
        chassis.body[f"wheel_{side}"].pos = [0, y, -lz]
        robot.find("geom", f"wheel_{side}").set_attributes(
            size=[r], mass=p.wheel_mass, friction=[p.wheel_friction, 0.005, 0.0001],
            solref=[p.contact_timeconst, 1])
        robot.find("actuator", f"wheel_{side}").set_attributes(
            kv=p.motor_kv, forcerange=[-p.motor_torque, p.motor_torque],
            ctrlrange=[-p.motor_max_speed, p.motor_max_speed])
    # the carrier's magnet acts at the lure's height (a virtual site 0.1 mm lower, so the
    # tendon never has zero length): the spatial tendon is then a horizontal spring
    robot.find("site", "magnet_carrier").pos = [0, 0, p.lure_height - 1e-4 - _carrier_z(p)]
    lure = robot.worldbody.body["lure"]
    lure.pos = [0, 0, p.lure_height]
    half = p.lure_length / 2 - p.lure_radius
    coef = [0.5 * p.lure_drag, 0.25 * p.lure_drag, 1.5 * p.lure_drag, 1.0, 1.0]
    robot.find("geom", "lure_hull").set_attributes(
        fromto=[-half, 0, 0, half, 0, 0], size=[p.lure_radius], mass=p.lure_mass, fluidcoef=coef)
    robot.find("geom", "lure_skin").mass = 0
    robot.find("geom", "lure_eye").set_attributes(
        pos=[0.32 * p.lure_length, 0.004, 0.004], size=[0.0025], mass=0)
    robot.find("actuator", "magnet_pull").set_attributes(
        kp=p.coupling_stiffness, kv=p.coupling_damping,
        forcerange=[-p.coupling_force, p.coupling_force])
    robot.find("actuator", "magnet_twist").set_attributes(
        kp=p.coupling_torque_stiffness, kv=p.coupling_torque_damping,
        forcerange=[-p.coupling_torque, p.coupling_torque])
    return robot


def compose(arena: SquareArena | RingArena, n_fish: int, params: PhysicsParams | None = None
            ) -> mjcf.RootElement:
    """The whole scene as one dm_control MJCF model (tank + robot + replayed fish)."""
    p = params or PhysicsParams()
    if isinstance(arena, SquareArena) and (arena.size > p.tank_size + 1e-9 or
                                           min(arena.origin) < -1e-9):
        raise ValueError(f"arena {arena} does not fit the {p.tank_size} m tank")
    root = mjcf.from_path(str(MODELS / "tank.xml"))
    _tank(root, p, arena)
    root.attach(_robot(p))
    fish = mjcf.from_path(str(MODELS / "fish.xml"), assets={"fish.stl": fish_stl(FISH_LENGTH)})
    root.attach(fish)
    for k in range(n_fish):
        body = root.worldbody.add("body", name=f"fish{k}", mocap=True, pos=[0.5, 0.5, 0.02])
        body.add("geom", name=f"fish{k}", dclass=fish.default.default["fish"])
    return root


@lru_cache(maxsize=16)
def _compiled(arena_key: tuple, n_fish: int, params: PhysicsParams) -> mujoco.MjModel:
    from ..arena import arena_from_dict
    root = compose(arena_from_dict(dict(arena_key)), n_fish, params)
    return mujoco.MjModel.from_xml_string(root.to_xml_string(), root.get_assets())


def compile_model(arena: SquareArena | RingArena, n_fish: int,
                  params: PhysicsParams | None = None) -> mujoco.MjModel:
    """The compiled MjModel for a configuration (cached: compiled once)."""
    key = tuple((k, tuple(v) if isinstance(v, list) else v) for k, v in arena.to_dict().items())
    return _compiled(key, n_fish, params or PhysicsParams())
