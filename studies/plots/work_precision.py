#!/usr/bin/env python3
"""Plots of a work-precision study (fctlab study, kind: work_precision).

Usage: python3 work_precision.py OUT
Reads OUT/work_precision.csv and writes, for every scene in it,
  OUT/work_precision_<scene>.png  velocity and stress L1 (% of scale) against solve time,
                                  log-log, one line per method (completed runs only);
  OUT/convergence_<scene>.png     the same errors against spacing, with the observed rate
                                  (least-squares slope) of each method in the legend.
"""
import csv
import math
import os
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

from profiles import save_figure  # noqa: E402  (this folder; never a half-written PNG)

STYLE_BY_DISC = {"fd": "-", "fv": "-.", "sph": "--"}
MARKERS = ["o", "s", "^", "v", "D", "P", "X", "*", "<", ">"]


def num(s):
    try:
        v = float(s)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def fit_rate(h, e):
    pts = [(math.log(a), math.log(b)) for a, b in zip(h, e) if a and b and a > 0 and b > 0]
    if len(pts) < 2:
        return None
    n = len(pts)
    sx = sum(p[0] for p in pts)
    sy = sum(p[1] for p in pts)
    sxx = sum(p[0] ** 2 for p in pts)
    sxy = sum(p[0] * p[1] for p in pts)
    den = n * sxx - sx * sx
    return (n * sxy - sx * sy) / den if den > 0 else None


def main(out):
    path = os.path.join(out, "work_precision.csv")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    scenes = OrderedDict()
    for r in rows:
        if r["status"] != "completed":
            continue
        if num(r["L1_rel"]) is None or num(r["wall_seconds"]) is None:
            continue
        scenes.setdefault(r["scene"], OrderedDict()).setdefault(r["method"], []).append(r)
    integrators = sorted({r["integrator"] for r in rows})
    marker_of = {name: MARKERS[i % len(MARKERS)] for i, name in enumerate(integrators)}
    for scene, methods in scenes.items():
        cmap = plt.get_cmap("tab20")
        colour = {m: cmap(i % 20) for i, m in enumerate(methods)}

        def style(m, rs):
            d = rs[0]["discretisation"]
            return dict(color=colour[m], linestyle=STYLE_BY_DISC.get(d, ":"),
                        marker=marker_of.get(rs[0]["integrator"], "o"), markersize=4, linewidth=1.2)

        # 1. Error against solve time.
        fig, axes = plt.subplots(1, 2, figsize=(15, 6.5))
        for m, rs in methods.items():
            rs = sorted(rs, key=lambda r: -float(r["spacing"]))
            t = [float(r["wall_seconds"]) for r in rs]
            axes[0].loglog(t, [100 * float(r["L1_rel"]) for r in rs], label=m, **style(m, rs))
            se = [num(r["stress_L1_rel"]) for r in rs]
            if all(v is not None for v in se):
                axes[1].loglog(t, [100 * v for v in se], label=m, **style(m, rs))
        axes[0].set_ylabel("velocity L1 error (% of impact speed)")
        axes[1].set_ylabel("stress L1 error (% of exact stress range)")
        for ax in axes:
            ax.set_xlabel("solve time (s), minimum of repeats")
            ax.grid(True, which="both", alpha=0.3)
        time_label = rows[0]["time"] if rows else ""
        fig.suptitle(f"Work-precision, scene {scene} (errors at t = {float(time_label) * 1e6:.3g} us; "
                     "line style: fd -, fv -., sph --; marker: integrator)")
        axes[1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))
        fig.tight_layout()
        save_figure(fig, os.path.join(out, f"work_precision_{scene}.png"), dpi=110, bbox_inches="tight")
        plt.close(fig)

        # 2. Error against spacing, observed rates.
        fig, axes = plt.subplots(1, 2, figsize=(15, 6.5))
        for m, rs in methods.items():
            rs = sorted(rs, key=lambda r: -float(r["spacing"]))
            h = [float(r["spacing"]) * 1e3 for r in rs]
            e = [float(r["L1_rel"]) for r in rs]
            p = fit_rate(h, e)
            axes[0].loglog(h, [100 * v for v in e], label=f"{m} (rate {p:.2f})" if p is not None else m,
                           **style(m, rs))
            se = [num(r["stress_L1_rel"]) for r in rs]
            if all(v is not None for v in se):
                q = fit_rate(h, se)
                axes[1].loglog(h, [100 * v for v in se],
                               label=f"{m} (rate {q:.2f})" if q is not None else m, **style(m, rs))
        for ax in axes:
            ax.set_xlabel("spacing h (mm)")
            ax.invert_xaxis()
            ax.grid(True, which="both", alpha=0.3)
            ax.legend(fontsize=6.5, loc="center left", bbox_to_anchor=(1.02, 0.5))
        axes[0].set_ylabel("velocity L1 error (% of impact speed)")
        axes[1].set_ylabel("stress L1 error (% of exact stress range)")
        fig.suptitle(f"Convergence, scene {scene}: observed rate = least-squares slope of log L1 on log h")
        fig.tight_layout()
        save_figure(fig, os.path.join(out, f"convergence_{scene}.png"), dpi=110, bbox_inches="tight")
        plt.close(fig)
    print(f"plots: {', '.join(f'work_precision_{s}.png, convergence_{s}.png' for s in scenes)} in {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: work_precision.py OUT")
    main(sys.argv[1])
