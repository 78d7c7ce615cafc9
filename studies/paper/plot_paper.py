#!/usr/bin/env python3
"""Figures of the paper comparison: python3 plot_paper.py OUT_DIR.

Reads OUT_DIR/table.csv (the runs), OUT_DIR/<label>/profiles.csv and exact.csv, and writes
OUT_DIR/<discretisation>_<field>.png: one panel per run, numerical profiles at every output
time with the exact solution drawn over them, plus OUT_DIR/l1_overshoot.png (bars).
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "plots"))
from profiles import exact_curves, save_figure  # noqa: E402  (one reader of exact.csv)

UNITS = {"velocity": ("velocity (m/s)", 1.0), "stress": ("stress (GPa)", 1e-9)}


def read_csv(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def runs_of(out):
    seen, runs = set(), []
    for r in read_csv(os.path.join(out, "table.csv")):
        if r["label"] not in seen:
            seen.add(r["label"])
            runs.append(r)
    return runs


def profile(out, label, field):
    """{time: ([X], [value])} from profiles.csv, points without the field skipped."""
    data = {}
    for r in read_csv(os.path.join(out, label, "profiles.csv")):
        if r[field] == "":
            continue
        xs, vs = data.setdefault(float(r["time"]), ([], []))
        xs.append(float(r["X"]))
        vs.append(float(r[field]))
    return data


def exact(out, label, field):
    """{time: ([X], [value])} with NaN separators between bodies (plots/profiles.py)."""
    path = os.path.join(out, label, "exact.csv")
    if not os.path.exists(path):
        return {}
    return exact_curves(read_csv(path), field, x_scale=1.0)


def main(out):
    runs = runs_of(out)
    groups = {}
    for r in runs:
        if r["status"] and r["discretisation"]:
            groups.setdefault(r["discretisation"], []).append(r)
    for disc, members in groups.items():
        for field, (ylabel, scale) in UNITS.items():
            n = len(members)
            cols = 2 if n > 1 else 1
            rows = (n + cols - 1) // cols
            fig, axes = plt.subplots(rows, cols, figsize=(6.5 * cols, 3.2 * rows), squeeze=False,
                                     sharex=True, sharey=True)
            for k, r in enumerate(members):
                ax = axes[k // cols][k % cols]
                num = profile(out, r["label"], field)
                ex = exact(out, r["label"], field)
                for i, t in enumerate(sorted(num)):
                    xs, vs = num[t]
                    ax.plot([1e3 * x for x in xs], [scale * v for v in vs], lw=1.0, color=f"C{i}",
                            label=f"t = {t * 1e6:.0f} us")
                    if t in ex:
                        exs, evs = ex[t]
                        ax.plot([1e3 * x for x in exs], [scale * v for v in evs], lw=0.8, ls="--",
                                color="k", label="exact" if i == 0 else None)
                ax.set_title(r["title"], fontsize=10)
                ax.grid(alpha=0.3)
                if k % cols == 0:
                    ax.set_ylabel(ylabel)
                if k // cols == rows - 1:
                    ax.set_xlabel("reference position X (mm)")
                ax.legend(fontsize=7, loc="best")
            for k in range(n, rows * cols):
                axes[k // cols][k % cols].axis("off")
            fig.suptitle(f"{disc.upper()}: {field}, flyer impact at 50 m/s (exact dashed)")
            fig.tight_layout()
            path = os.path.join(out, f"{disc}_{field}.png")
            save_figure(fig, path, dpi=110)
            plt.close(fig)
            print("wrote", path)

    # Bars: L1 (% of scale) and overshoot (%) of velocity at each time, every run.
    rows = [r for r in read_csv(os.path.join(out, "table.csv")) if r["field"] == "velocity"]
    times = sorted({float(r["time"]) for r in rows})
    labels = [r["title"] for r in runs if r["discretisation"]]
    fig, axes = plt.subplots(1, 2, figsize=(13, 0.45 * len(labels) + 1.8))
    h = 0.8 / max(1, len(times))
    for j, t in enumerate(times):
        sel = {r["title"]: r for r in rows if float(r["time"]) == t}
        ys = [i + j * h for i in range(len(labels))]
        axes[0].barh(ys, [100 * float(sel[l]["L1_rel"]) if l in sel else 0 for l in labels], h,
                     label=f"{t * 1e6:.0f} us")
        axes[1].barh(ys, [100 * float(sel[l]["overshoot"]) if l in sel else 0 for l in labels], h,
                     label=f"{t * 1e6:.0f} us")
    for ax, title in zip(axes, ["velocity L1 error (% of impact speed)",
                                "velocity overshoot (% of the jump)"]):
        ax.set_yticks([i + 0.4 - h / 2 for i in range(len(labels))])
        ax.set_yticklabels(labels if ax is axes[0] else [""] * len(labels), fontsize=8)
        ax.invert_yaxis()
        ax.set_xlabel(title)
        ax.grid(alpha=0.3, axis="x")
        ax.legend(fontsize=8)
    fig.tight_layout()
    path = os.path.join(out, "l1_overshoot.png")
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    print("wrote", path)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: plot_paper.py OUT_DIR")
    main(sys.argv[1])
