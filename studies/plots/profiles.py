#!/usr/bin/env python3
"""Profiles of one run: python3 profiles.py OUT_DIR.

Reads OUT_DIR/profiles.csv (and OUT_DIR/exact.csv when the scene has an exact solution) as
`fctlab run` writes them and writes OUT_DIR/profiles.png: velocity (m/s) and stress (GPa,
tension positive) against the reference position X (mm), one curve per output time, the
exact solution dashed over each. `fctlab run --plot` runs this script (embedded in the
executable) after the run. FD files hold velocity on node rows and stress on cell rows: each
field is drawn from the rows that have it.
"""
import csv
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

FIELDS = [("velocity", "velocity (m/s)", 1.0), ("stress", "stress (GPa)", 1e-9)]


def save_figure(fig, path, **kwargs):
    """Writes the figure under a temporary name first: a script stopped mid-write (fctlab
    stops it with SIGTERM on an interrupt) never leaves a half-written PNG under its name."""
    tmp = path + ".tmp.png"
    fig.savefig(tmp, **kwargs)
    os.replace(tmp, path)


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def curves(rows, field, x_key="X"):
    """{time: {body: ([X in mm], [value])}}, rows without the field skipped."""
    data = {}
    for r in rows:
        if r.get(field, "") == "" or r.get(x_key, "") == "":
            continue
        per_body = data.setdefault(float(r["time"]), {})
        xs, vs = per_body.setdefault(r.get("body", ""), ([], []))
        xs.append(1e3 * float(r[x_key]))
        vs.append(float(r[field]))
    return data


def exact_curves(rows, field, x_scale=1e3):
    """{time: ([X * x_scale], [value])} from the rows of an exact.csv (default X in mm); an
    empty X separates bodies (a gap in the line). Also used by studies/paper/plot_paper.py."""
    data = {}
    for r in rows:
        if r["field"] != field:
            continue
        xs, vs = data.setdefault(float(r["time"]), ([], []))
        if r["X"] == "":
            xs.append(math.nan)
            vs.append(math.nan)
        else:
            xs.append(x_scale * float(r["X"]))
            vs.append(float(r["value"]))
    return data


def main(out):
    rows = read_rows(os.path.join(out, "profiles.csv"))
    if not rows:
        sys.exit(f"{out}/profiles.csv has no rows to plot")
    exact_path = os.path.join(out, "exact.csv")
    exact_rows = read_rows(exact_path) if os.path.exists(exact_path) else []
    times = sorted({float(r["time"]) for r in rows})
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    fig, axes = plt.subplots(2, 1, figsize=(10, 7), sharex=True)
    for ax, (field, label, scale) in zip(axes, FIELDS):
        num = curves(rows, field)
        ex = exact_curves(exact_rows, field)
        for k, t in enumerate(times):
            colour = colours[k % len(colours)]
            for b, (xs, vs) in enumerate(num.get(t, {}).values()):
                ax.plot(xs, [v * scale for v in vs], color=colour, lw=1.2,
                        label=f"t = {t * 1e6:.4g} us" if b == 0 else None)
            if t in ex:
                xs, vs = ex[t]
                ax.plot(xs, [v * scale for v in vs], color="black", ls="--", lw=0.8,
                        label="exact" if k == 0 else None)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[-1].set_xlabel("reference position X (mm)")
    title = os.path.basename(os.path.normpath(out))
    summary_path = os.path.join(out, "summary.json")
    if os.path.exists(summary_path):  # the scene's name and method, as the run resolved them
        with open(summary_path) as f:
            summary = json.load(f)
        method = summary.get("method", {})
        stab = method.get("stabilisation", "")
        stab = "+".join(stab) if isinstance(stab, list) else str(stab)
        title = f"{summary.get('scene', title)}: {method.get('discretisation', '')}, {stab}"
    fig.suptitle(title + (" (exact dashed)" if exact_rows else ""))
    fig.tight_layout()
    path = os.path.join(out, "profiles.png")
    save_figure(fig, path, dpi=110)
    print(f"plot: {path}")


if __name__ == "__main__":
    if len(sys.argv) != 2:
        sys.exit("usage: profiles.py OUT_DIR")
    main(sys.argv[1])
