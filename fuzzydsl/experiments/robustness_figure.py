"""The figure of a robustness study: the RMSE histogram (median, p95 and the failure bound
marked) and the worst robot's path (top view, desired vs actual) and error over time."""

from __future__ import annotations

from typing import Any

import numpy as np

from fuzzydsl.experiments.batch_run import ChunkResult
from fuzzydsl.experiments.figures import COLOURS, _plt, _save


def robustness_figure(data: dict[str, Any], worst: ChunkResult, out: str) -> None:
    """Write the PNG ``out``."""
    plt = _plt()
    fig, (ax_h, ax_p, ax_e) = plt.subplots(1, 3, figsize=(15, 4.6))
    rmse = np.array([np.nan if x is None else x for x in data["per_robot_rmse_mm"]])
    finite = rmse[np.isfinite(rmse)]
    colour = COLOURS.get(data["controller"], "tab:blue")
    if finite.size:
        ax_h.hist(finite, bins=max(5, min(50, int(np.sqrt(finite.size)) * 2)), color=colour,
                  alpha=0.8)
    stats = data["rmse_mm"]
    for value, style, label in ((stats["median"], "-", "median"), (stats["p95"], "--", "p95"),
                                (data["failure_rmse_mm"], ":", "failure bound")):
        if value is not None:
            ax_h.axvline(value, color="k", ls=style, lw=1, label=f"{label} {value:.3f} mm")
    ax_h.set_xlabel("path RMSE (mm)")
    ax_h.set_ylabel("robots")
    ax_h.set_title(f"{data['controller'].upper()} on {data['path']}: {data['robots']} plants, "
                   f"{100 * data['failure_rate']:.1f} % fail")
    ax_h.legend(fontsize=8)
    tr = worst.trace or {}
    if tr:
        on = tr["t_s"] >= 0
        d, a = tr["desired_mm"][on], tr["actual_mm"][on]
        ax_p.plot(d[:, 0], d[:, 1], "--", color=COLOURS["desired"], lw=1.2, label="desired")
        ax_p.plot(a[:, 0], a[:, 1], color=colour, lw=0.8, label="worst robot")
        ax_p.set_aspect("equal", adjustable="datalim")
        ax_p.legend(fontsize=8)
        err = np.linalg.norm(tr["actual_mm"] - tr["desired_mm"], axis=1)
        ax_e.plot(tr["t_s"][on], err[on], color=colour, lw=0.8)
    w = data["worst"]
    rm = "diverged" if w["rmse_mm"] is None else f"RMSE {w['rmse_mm']:.3f} mm"
    ax_p.set_title(f"worst robot #{w['index']} ({rm}), top view", fontsize=10)
    ax_p.set_xlabel("x (mm)")
    ax_p.set_ylabel("y (mm)")
    ax_p.grid(True, lw=0.3)
    ax_e.set_xlabel("path time (s)")
    ax_e.set_ylabel("tip error (mm)")
    ax_e.set_title("worst robot: tracking error", fontsize=10)
    ax_e.grid(True, lw=0.3)
    fig.tight_layout()
    _save(fig, out)
