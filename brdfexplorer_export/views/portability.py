"""The figure of `brdfx check --portability -o FIG`: where its findings happen."""
from __future__ import annotations

import os

import numpy as np

from . import plots


def _short(where: str) -> str:
    path, _, rest = where.partition(":")
    return os.path.basename(path) + ":" + rest


def figure(report: dict, path, force: bool = False) -> str:
    """Where the findings happen: L and V of their samples on the sphere, theta
    radially (0 at the centre, 90 deg the horizon circle, 180 the rim), one colour per
    finding."""
    plots.check_output(path, force)
    import matplotlib.pyplot as plt
    plan = report["_plan"]
    fig, axes = plt.subplots(1, 2, subplot_kw={"projection": "polar"}, figsize=(8, 4.4))
    rng = np.random.default_rng(0)
    for k, (where, hits) in enumerate(report["_hits"]):
        lanes = np.unique(np.concatenate([np.nonzero(h)[0] for h in hits.values()]))
        if lanes.size > 2000:
            lanes = rng.choice(lanes, 2000, replace=False)
        for ax, D in zip(axes, (plan.L, plan.V)):
            d = D[lanes]
            th = np.degrees(np.arccos(np.clip(d[:, 2], -1, 1)))
            ph = np.arctan2(d[:, 1], d[:, 0])
            ax.scatter(ph, th, s=9, alpha=0.5, color=f"C{k % 10}",
                       label=_short(where) if ax is axes[0] else None)
    for ax, name in zip(axes, ("L", "V")):
        ax.set_ylim(0, 180)
        ax.set_yticks([45, 90, 135])
        ax.set_title(f"{name}: theta radially (90 = horizon), phi around", fontsize=9)
    fig.suptitle(f"{os.path.basename(report['file'])}: {report['verdict']}", fontsize=10)
    if report["_hits"]:
        fig.legend(loc="lower center", ncol=3, fontsize=7)
    return plots.save(fig, path, force)
