#!/usr/bin/env python3
"""Plots of a stability study (fctlab study, kind: stability).

Usage: python3 stability.py OUT
Reads OUT/stability.csv and writes
  OUT/stability.png               the largest stable Courant number of every method (rows) in
                                  every bisection case without a sweep (columns), as a map;
  OUT/stability_<case>.png        for a bisection case with a sweep: largest stable Courant
                                  number against the swept value, one line per method;
                                  for a fixed case with a sweep: velocity L1 (% of impact speed)
                                  and energy change (%) against the swept value.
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
import numpy as np  # noqa: E402


def num(s):
    try:
        v = float(s)
        return v if math.isfinite(v) else None
    except (TypeError, ValueError):
        return None


def main(out):
    with open(os.path.join(out, "stability.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    cases = OrderedDict()
    for r in rows:
        cases.setdefault(r["case"], []).append(r)
    made = []

    # 1. Map of the largest stable Courant number (bisection cases without a sweep).
    plain = [c for c, rs in cases.items() if rs[0]["mode"] == "bisect" and not rs[0]["parameter"]]
    if plain:
        methods = []
        for c in plain:
            for r in cases[c]:
                if r["method"] not in methods:
                    methods.append(r["method"])
        grid = np.full((len(methods), len(plain)), np.nan)
        text = [["" for _ in plain] for _ in methods]
        for j, c in enumerate(plain):
            for r in cases[c]:
                i = methods.index(r["method"])
                v = num(r["max_stable_cfl"])
                if v is not None:
                    grid[i, j] = v
                    text[i][j] = (">=" if r["outcome"] == "stable_at_max" else "") + f"{v:.3g}"
                else:
                    text[i][j] = {"unstable_at_min": "<min"}.get(r["outcome"], r["outcome"])
        fig, ax = plt.subplots(figsize=(2.2 + 1.6 * len(plain), 1.2 + 0.38 * len(methods)))
        im = ax.imshow(grid, cmap="viridis", aspect="auto", vmin=0,
                       vmax=max(2.0, np.nanmax(grid) if np.isfinite(grid).any() else 2.0))
        ax.set_xticks(range(len(plain)))
        ax.set_xticklabels(plain, rotation=20, ha="right")
        ax.set_yticks(range(len(methods)))
        ax.set_yticklabels(methods, fontsize=8)
        for i in range(len(methods)):
            for j in range(len(plain)):
                v = grid[i, j]
                colour = "white" if (not np.isfinite(v) or v < 0.6 * np.nanmax(grid)) else "black"
                ax.text(j, i, text[i][j], ha="center", va="center", fontsize=8, color=colour)
        fig.colorbar(im, ax=ax, label="largest stable Courant number")
        ax.set_title("Largest stable Courant number (bisection; test: no non-finite values, "
                     "energy growth <= 1 %)", fontsize=9)
        fig.tight_layout()
        save_figure(fig, os.path.join(out, "stability.png"), dpi=110)
        plt.close(fig)
        made.append("stability.png")

    # 2. Sweeps.
    for c, rs in cases.items():
        param = rs[0]["parameter"]
        if not param or rs[0]["mode"] == "spacing_limits":
            continue
        values = []
        for r in rs:
            if r["value"] not in values:
                values.append(r["value"])
        xs = [num(v) for v in values]
        numeric = all(x is not None for x in xs)
        logx = numeric and min(xs) > 0 and max(xs) / min(xs) >= 20
        by = OrderedDict()
        for r in rs:
            by.setdefault((r["method"], r["cfl"] if rs[0]["mode"] == "fixed" else ""), []).append(r)

        def xval(r):
            return num(r["value"]) if numeric else values.index(r["value"])

        if rs[0]["mode"] == "bisect":
            fig, ax = plt.subplots(figsize=(7.5, 4.8))
            for (m, _), lst in by.items():
                pts = [(xval(r), num(r["max_stable_cfl"])) for r in lst if num(r["max_stable_cfl"]) is not None]
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=m)
                bad = [xval(r) for r in lst if num(r["max_stable_cfl"]) is None]
                if bad:
                    ax.plot(bad, [0] * len(bad), "x", color="red", markersize=9,
                            label=f"{m}: unstable at the smallest C tried")
            ax.set_ylabel("largest stable Courant number")
            ax.set_ylim(bottom=0)
            axes = [ax]
        else:
            fig, axes = plt.subplots(1, 2, figsize=(13, 4.8))
            for (m, cfl), lst in by.items():
                lab = f"{m} (C {cfl})"
                pts = [(xval(r), num(r["L1_rel"])) for r in lst if num(r["L1_rel"]) is not None]
                if pts:
                    axes[0].plot([p[0] for p in pts], [100 * p[1] for p in pts], "o-", label=lab)
                pts = [(xval(r), num(r["energy_rel_change"])) for r in lst
                       if num(r["energy_rel_change"]) is not None and r["outcome"] != "unstable"
                       or (num(r["energy_rel_change"]) is not None and abs(num(r["energy_rel_change"])) < 10)]
                if pts:
                    axes[1].plot([p[0] for p in pts], [100 * p[1] for p in pts], "o-", label=lab)
            axes[0].set_ylabel("velocity L1 (% of impact speed)")
            axes[1].set_ylabel("total energy change (%)")
            axes[1].axhline(1.0, color="red", linewidth=0.8, linestyle="--")
            axes[1].text(0.01, 0.98, "dashed: the test's 1 % growth limit", transform=axes[1].transAxes,
                         va="top", fontsize=8, color="red")
        for ax in axes:
            ax.set_xlabel(param)
            if logx:
                ax.set_xscale("log")
            if not numeric:
                ax.set_xticks(range(len(values)))
                ax.set_xticklabels(values)
            ax.grid(True, alpha=0.3)
        axes[-1].legend(fontsize=7, loc="center left", bbox_to_anchor=(1.02, 0.5))
        fig.suptitle(f"case {c}", fontsize=10)
        fig.tight_layout()
        name = f"stability_{c}.png"
        save_figure(fig, os.path.join(out, name), dpi=110, bbox_inches="tight")
        plt.close(fig)
        made.append(name)
    print(f"plots: {', '.join(made)} in {out}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: stability.py OUT")
    main(sys.argv[1])
