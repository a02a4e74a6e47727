"""The paper's five behavioural features, as samples drawn from one trajectory.

- ``D`` inter-individual distances: every pair of agents at every frame (the group's);
- ``L`` linear speeds, ``A`` angular speeds, ``W`` distances to the nearest wall: of
  the focal agent (a robot) or of every agent when the group is scored as a whole;
- ``P`` polarisation, per frame: ``|(1/N) sum_i u_i|`` over the unit headings of the
  agents whose heading is known at that frame (at least two), in [0, 1].

Samples that are NaN (gaps, unknown headings) are dropped; nothing is filled in.
"""

from __future__ import annotations

import numpy as np

from .trajectory import Trajectory

FEATURES: tuple[str, ...] = ("D", "L", "A", "P", "W")
FEATURE_NAMES = {
    "D": "inter-individual distance",
    "L": "linear speed",
    "A": "angular speed",
    "P": "polarisation",
    "W": "distance to nearest wall",
}
FEATURE_UNITS = {"D": "m", "L": "m/s", "A": "rad/s", "P": "", "W": "m"}


def pair_distances(positions: np.ndarray) -> np.ndarray:
    """Distances between every pair i < j of agents, shape (T, N(N-1)/2)."""
    i, j = np.triu_indices(positions.shape[1], k=1)
    d = positions[:, i] - positions[:, j]
    return np.hypot(d[..., 0], d[..., 1])


def heading_sums(heading: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per frame: sums of cos and sin of the known headings (T, N), and their count."""
    ok = np.isfinite(heading)
    h = np.where(ok, heading, 0.0)
    return (np.where(ok, np.cos(h), 0.0).sum(axis=1), np.where(ok, np.sin(h), 0.0).sum(axis=1),
            ok.sum(axis=1))


def polarisation_from_sums(c: np.ndarray, s: np.ndarray, n: np.ndarray,
                           min_agents: int = 2) -> np.ndarray:
    with np.errstate(invalid="ignore", divide="ignore"):
        p = np.hypot(c, s) / n
    return np.where(n >= min_agents, p, np.nan)


def polarisation(heading: np.ndarray, min_agents: int = 2) -> np.ndarray:
    """Group polarisation per frame from headings (T, N); NaN headings are skipped."""
    return polarisation_from_sums(*heading_sums(heading), min_agents=min_agents)


def finite(x: np.ndarray) -> np.ndarray:
    x = np.asarray(x, dtype=float).ravel()
    return x[np.isfinite(x)]


def resolve_focal(traj: Trajectory, focal: int | str | None = "auto") -> int | None:
    """The agent scored individually: ``"auto"`` = the robot if there is exactly one."""
    if focal == "auto":
        robots = traj.robot_indices
        if len(robots) > 1:
            raise ValueError(f"{traj.name}: {len(robots)} robots; pass focal= explicitly")
        return robots[0] if robots else None
    if focal is not None and not 0 <= int(focal) < traj.n_agents:
        raise ValueError(f"{traj.name}: focal agent {focal} out of range 0..{traj.n_agents - 1}")
    return None if focal is None else int(focal)


def feature_samples(traj: Trajectory, focal: int | str | None = "auto") -> dict[str, np.ndarray]:
    """Finite samples of D, L, A, P, W for one trajectory.

    ``focal=None`` scores the whole group (every agent's L, A, W); an index (or
    ``"auto"`` with one robot present) scores that agent's own L, A, W and the
    group's D and P.
    """
    f = resolve_focal(traj, focal)
    who = slice(None) if f is None else slice(f, f + 1)
    return {
        "D": finite(pair_distances(traj.positions)),
        "L": finite(traj.speed[:, who]),
        "A": finite(traj.angular_speed[:, who]),
        "P": finite(polarisation(traj.heading)),
        "W": finite(traj.wall_distance[:, who]),
    }
