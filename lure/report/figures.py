"""The report's matplotlib figures (Agg backend), as in the paper's Figs. 2-4.

Every function takes plain data (scores, histogram counts, positions) and returns a
``Figure``; ``save`` writes it as PNG and PDF.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Circle, Patch, Rectangle  # noqa: E402

from ..arena import Arena, RingArena  # noqa: E402
from ..features import FEATURE_NAMES, FEATURE_UNITS, FEATURES  # noqa: E402
from .runs import CONTROL, SCORE_KEYS  # noqa: E402

KNOWN_COLOURS = {CONTROL: "0.45", "Sim-MonoObj-MLP": "tab:orange",
                 "Sim-MultiObj-MLP": "tab:blue", "Sim-MultiObj-ESN": "tab:green",
                 "Sim-MonoObj-ESN": "tab:olive", "Phys-MonoObj-MLP": "tab:red",
                 "Phys-MultiObj-MLP": "tab:purple", "Phys-MultiObj-ESN": "tab:cyan",
                 "Phys-MonoObj-ESN": "tab:pink"}
SCORE_LABELS = {**{k: FEATURE_NAMES[k] for k in FEATURES}, "S": "biomimetic score S"}


def case_colours(cases: Sequence[str]) -> dict[str, str]:
    """A fixed colour for the known cases, the remaining tab10 colours for the others."""
    spare = [c for c in (f"C{i}" for i in range(10))
             if matplotlib.colors.to_hex(c) not in
             {matplotlib.colors.to_hex(v) for v in KNOWN_COLOURS.values()}] or ["k"]
    out, k = {}, 0
    for c in cases:
        if c in KNOWN_COLOURS:
            out[c] = KNOWN_COLOURS[c]
        else:
            out[c], k = spare[k % len(spare)], k + 1
    return out


def save(fig: Figure, out: Path, name: str) -> list[Path]:
    """Write ``fig`` as ``out/name.png`` and ``out/name.pdf``; close it."""
    out.mkdir(parents=True, exist_ok=True)
    paths = [out / f"{name}.png", out / f"{name}.pdf"]
    fig.savefig(paths[0], dpi=150)
    fig.savefig(paths[1])
    plt.close(fig)
    return paths


def _axis_label(feature: str) -> str:
    unit = FEATURE_UNITS[feature]
    name = FEATURE_NAMES[feature]
    return f"{name} ({unit})" if unit else f"{name} (0-1)"


def scores_figure(scores: Mapping[str, Sequence[Mapping[str, float]]],
                  colours: Mapping[str, str]) -> Figure:
    """Box plots with points of each score (D..W, S) per case, over runs (Fig. 2)."""
    cases = list(scores)
    n = len(cases)
    width = 0.8 / max(n, 1)
    fig, ax = plt.subplots(figsize=(max(8.0, 1.6 + 0.45 * n * len(SCORE_KEYS)), 4.6),
                           layout="constrained")
    rng = np.random.default_rng(0)
    for g, key in enumerate(SCORE_KEYS):
        for j, case in enumerate(cases):
            vals = np.array([s[key] for s in scores[case]], dtype=float)
            vals = vals[np.isfinite(vals)]
            if vals.size == 0:
                continue
            x = g + (j - (n - 1) / 2) * width
            bp = ax.boxplot(vals, positions=[x], widths=width * 0.8, patch_artist=True,
                            showfliers=False, manage_ticks=False)
            for patch in bp["boxes"]:
                patch.set(facecolor=colours[case], alpha=0.35, edgecolor=colours[case])
            for part in ("whiskers", "caps", "medians"):
                for line in bp[part]:
                    line.set(color=colours[case], linewidth=1.3)
            jitter = rng.uniform(-0.25, 0.25, vals.size) * width
            ax.plot(x + jitter, vals, "o", ms=4, color=colours[case], mec="k", mew=0.4,
                    zorder=3)
    for g in range(1, len(SCORE_KEYS)):
        ax.axvline(g - 0.5, color="0.85", lw=0.8, zorder=0)
    ax.set_xticks(range(len(SCORE_KEYS)),
                  [f"{SCORE_LABELS[k]}\n({k})" if k != "S" else "biomimetic\nscore (S)"
                   for k in SCORE_KEYS])
    ax.set_xlim(-0.5, len(SCORE_KEYS) - 0.5)
    ax.set_ylabel("similarity to fish  (1 - Hellinger distance)")
    ax.set_ylim(top=1.0)
    ax.grid(axis="y", alpha=0.3)
    counts = {c: len(scores[c]) for c in cases}
    fig.legend(handles=[Patch(facecolor=colours[c], edgecolor=colours[c], alpha=0.6,
                              label=f"{c} (n={counts[c]})") for c in cases],
               loc="outside lower center", fontsize=9, ncols=min(n, 5), frameon=False)
    ax.set_title("Similarity scores per feature and biomimetic score, per case (points: "
                 "runs; Control: leave-one-out fish trials)")
    return fig


def distributions_figure(fish: Mapping[str, np.ndarray],
                         cases: Mapping[str, Mapping[str, np.ndarray]],
                         edges: Mapping[str, np.ndarray], colours: Mapping[str, str]) -> Figure:
    """Normalised histograms of the five features: fish vs robot groups per case (Fig. 3)."""
    fig, axes = plt.subplots(2, 3, figsize=(13, 7.2), layout="constrained")
    flat = axes.ravel()
    for ax, key in zip(flat, FEATURES, strict=False):
        e = edges[key]
        f = fish[key] / fish[key].sum()
        ax.stairs(f, e, fill=True, color=colours.get(CONTROL, "0.45"), alpha=0.35)
        ax.stairs(f, e, color=colours.get(CONTROL, "0.45"), lw=1.5)
        for case, counts in cases.items():
            c = counts[key]
            if c.sum() > 0:
                ax.stairs(c / c.sum(), e, color=colours[case], lw=1.6)
        ax.set_xlabel(_axis_label(key))
        ax.set_ylabel("fraction of samples per bin")
        ax.set_title(f"{key}: {FEATURE_NAMES[key]}")
        ax.set_xlim(e[0], e[-1])
        ax.grid(alpha=0.3)
    leg = flat[len(FEATURES)]
    leg.axis("off")
    handles = [Patch(facecolor=colours.get(CONTROL, "0.45"), alpha=0.5,
                     label="fish (Control, pooled trials)")]
    handles += [Line2D([], [], color=colours[c], lw=2, label=f"{c} (robot in 4 fish)")
                for c in cases]
    leg.legend(handles=handles, loc="center", fontsize=10, title="group")
    if not cases:
        leg.text(0.5, 0.15, "no robot trajectories could be rebuilt", ha="center",
                 transform=leg.transAxes, color="0.4")
    fig.suptitle("Feature distributions: fish-only groups vs groups with the robot "
                 "(robot's L, A, W; group's D, P); out-of-range values in the edge bins")
    return fig


def draw_arena(ax: plt.Axes, arena: Arena | None, **kw: object) -> None:
    """The arena's walls as an outline; equal aspect, limits a little beyond the walls."""
    style = {"fill": False, "edgecolor": "k", "lw": 1.5, **kw}
    if isinstance(arena, RingArena):
        for r in (arena.r_outer, arena.r_inner):
            if r > 0:
                ax.add_patch(Circle(arena.centre, r, **style))
    elif arena is not None:
        x0, y0, x1, y1 = arena.bounds
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, **style))
    if arena is not None:
        x0, y0, x1, y1 = arena.bounds
        pad = 0.03 * max(x1 - x0, y1 - y0)
        ax.set_xlim(x0 - pad, x1 + pad)
        ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def density(positions: np.ndarray, arena: Arena, bins: int = 40) -> np.ndarray:
    """Presence probability density (1/m^2) of positions (..., 2) on a grid over the arena."""
    xy = np.asarray(positions, dtype=float).reshape(-1, 2)
    xy = xy[np.isfinite(xy).all(axis=1)]
    x0, y0, x1, y1 = arena.bounds
    h, _, _ = np.histogram2d(xy[:, 0], xy[:, 1], bins=bins, range=[[x0, x1], [y0, y1]])
    cell = (x1 - x0) * (y1 - y0) / bins**2
    return h / max(h.sum(), 1.0) / cell


def traces_figure(paths: Mapping[str, tuple[np.ndarray, str] | None],
                  maps: Mapping[str, np.ndarray | None], arena: Arena | None,
                  colours: Mapping[str, str]) -> Figure:
    """Top: a 1-minute path of one agent per case; bottom: presence density maps (Fig. 4).

    ``paths[case]`` is (positions (T, 2), label) and ``maps[case]`` a ``density`` grid.
    """
    cases = list(paths)
    n = len(cases)
    fig, axes = plt.subplots(2, n, figsize=(3.3 * n + 1.2, 7.2), squeeze=False,
                             layout="constrained")
    for j, case in enumerate(cases):
        top, bottom = axes[0, j], axes[1, j]
        got = paths[case]
        if got is not None:
            xy, label = got
            top.plot(xy[:, 0], xy[:, 1], color=colours[case], lw=0.9)
            ok = np.flatnonzero(np.isfinite(xy).all(axis=1))
            if ok.size:
                top.plot(*xy[ok[0]], "o", color="k", ms=5, label="start")
                top.plot(*xy[ok[-1]], "s", color="k", ms=4, mfc="w", label="end")
            top.set_title(f"{case}\n{label}", fontsize=9)
        else:
            top.set_title(f"{case}\n(not re-simulated)", fontsize=9)
            top.text(0.5, 0.5, "no trajectory", ha="center", va="center",
                     transform=top.transAxes, color="0.4")
        draw_arena(top, arena)
        m = maps.get(case)
        if m is not None and arena is not None:
            x0, y0, x1, y1 = arena.bounds
            vmax = float(np.quantile(m[m > 0], 0.99)) if np.any(m > 0) else 1.0
            image = bottom.imshow(m.T, origin="lower", extent=(x0, x1, y0, y1), cmap="magma",
                                  vmin=0, vmax=vmax, interpolation="nearest")
            fig.colorbar(image, ax=bottom, location="bottom", shrink=0.8, extend="max",
                         pad=0.02, label="presence probability density (1/m²)")
        else:
            bottom.text(0.5, 0.5, "no positions", ha="center", va="center",
                        transform=bottom.transAxes, color="0.4")
        draw_arena(bottom, arena, edgecolor="0.6")
        bottom.set_title("presence density" + (" (all fish)" if case == CONTROL
                                               else " (robot)") + ", own colour scale",
                         fontsize=9)
    axes[0, 0].legend(loc="upper right", fontsize=7, framealpha=0.8)
    fig.suptitle("A: 1-minute trajectory of one agent per case   "
                 "B: presence probability density in the arena")
    return fig


def evolution_figure(logs: Mapping[str, Sequence[tuple[str, Mapping[str, np.ndarray]]]],
                     colours: Mapping[str, str]) -> Figure:
    """Best and mean S per generation, one line per run, coloured by case."""
    fig, axes = plt.subplots(1, 2, figsize=(12, 4.6), sharey=True, layout="constrained")
    for case, runs in logs.items():
        for _, log in runs:
            if "generation" not in log:
                continue
            g = log["generation"]
            for ax, key in zip(axes, ("best_S", "mean_S"), strict=True):
                if key in log:
                    ax.plot(g, log[key], color=colours[case], lw=1.4, alpha=0.85,
                            marker="." if len(g) < 30 else None)
    for ax, what in zip(axes, ("best S of the generation", "mean S of the population"),
                        strict=True):
        ax.set_xlabel("generation")
        ax.set_title(what)
        ax.grid(alpha=0.3)
        ax.xaxis.get_major_locator().set_params(integer=True)
    axes[0].set_ylabel("biomimetic score S")
    axes[0].legend(handles=[Line2D([], [], color=colours[c], lw=2,
                                   label=f"{c} ({len(r)} run{'s' * (len(r) != 1)})")
                            for c, r in logs.items()], fontsize=8, loc="lower right")
    fig.suptitle("Evolution of the biomimetic score (one line per run)")
    return fig


__all__ = ["case_colours", "density", "distributions_figure", "draw_arena",
           "evolution_figure", "save", "scores_figure", "traces_figure"]
