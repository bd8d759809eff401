#!/usr/bin/env python3
"""Bifurcation (orbit) diagram from a `gallop orbit --out FILE` CSV.

    tools/plot orbit CSV --out PNG [--key KEY] [--panels phase,velocity] [--logx yes|no|auto]

The CSV has the header `value,class,period,cycles,phase,velocity,foot`: one row
per kept impact-section point, `value` the varied key's value, `phase` omega t
mod 2 pi in [0, 2 pi), `velocity` the relative velocity before impact, `foot`
counted from 0. Lines starting with `#` are comments; a `vary=KEY` or `key=KEY`
field in one names the varied key (--key overrides; the x label then carries the
key's unit).

Top panel: phase vs value; bottom panel: velocity vs value (|velocity| on a log
scale with --vlog); points coloured by foot. A strip under the panels shows each
value's class (periodic / chaotic / ...), with P/K annotated where it changes.
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gallop_csv as gc  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

PROG = "plot_orbit"
FOOT_COLOURS = gc.FOOT_COLOURS  # no hue of the class palette (the strip below)
CLASS_COLOURS = gc.CLASS_COLOURS


def main(argv=None):
    p = argparse.ArgumentParser(prog="tools/plot orbit", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="gallop orbit CSV")
    p.add_argument("--out", required=True, help="PNG to write")
    p.add_argument("--key", default=None, help="the varied design key, for the x label")
    p.add_argument("--panels", default="phase,velocity", help="phase, velocity or both (default phase,velocity)")
    p.add_argument("--logx", choices=["auto", "yes", "no"], default="auto")
    p.add_argument("--vlog", action="store_true", help="velocity panel: |velocity| on a log scale")
    p.add_argument("--title", default=None)
    p.add_argument("--size", type=float, default=None, help="marker size (default from the point count)")
    p.add_argument("--dpi", type=int, default=160, help="resolution of the PNG (default 160)")
    a = p.parse_args(argv)
    panels = [x.strip() for x in a.panels.split(",") if x.strip()]
    if not panels or any(x not in ("phase", "velocity") for x in panels):
        gc.fail(PROG, f"--panels {a.panels}: expected phase, velocity or phase,velocity")

    try:
        meta, header, rows = gc.read_orbit(a.csv)
    except gc.InputError as e:
        gc.fail(PROG, str(e))
    key = a.key or meta.get("vary") or meta.get("key")
    if key and "=" in key:
        key = key.split("=", 1)[0]
    try:
        value = np.array([float(r["value"]) for r in rows])
        phase = np.array([gc.to_float(r["phase"]) for r in rows])
        vel = np.array([gc.to_float(r["velocity"]) for r in rows])
        foot = np.array([int(r["foot"]) if r["foot"] != "" else -1 for r in rows])
    except ValueError as e:
        gc.fail(PROG, f"{a.csv}: a value, phase, velocity or foot field is not a number ({e})")
    classes = [r["class"] for r in rows]

    uniq = sorted(set(value.tolist()))
    if not uniq:
        gc.fail(PROG, f"{a.csv}: no data rows")
    xlog = a.logx == "yes" or (a.logx == "auto" and gc.is_log_spaced(uniq))
    if xlog and uniq[0] <= 0:
        gc.fail(PROG, f"{a.csv}: --logx needs positive values")

    # one class (and P/K) per value: the first row of that value
    per_value = {}
    for r, v in zip(rows, value):
        per_value.setdefault(v, (r["class"], r["period"], r["cycles"]))

    n = len(rows)
    size = a.size or max(1.0, min(8.0, 8000.0 / max(1, n)))
    heights = [3] * len(panels) + [0.35]
    fig, axs = plt.subplots(len(panels) + 1, 1, figsize=(10, 3.3 * len(panels) + 1.2), sharex=True,
                            gridspec_kw={"height_ratios": heights})
    feet = sorted(set(foot.tolist()))
    for ax, what in zip(axs, panels):
        for f in feet:
            m = foot == f
            if what == "phase":
                y = phase[m]
            else:
                y = np.abs(vel[m]) if a.vlog else vel[m]
            ax.scatter(value[m], y, s=size, c=FOOT_COLOURS[f % len(FOOT_COLOURS)] if f >= 0 else "k",
                       marker=".", linewidths=0, rasterized=True)
        if what == "phase":
            ax.set_ylim(0, 2 * math.pi)
            ax.set_yticks([0, math.pi / 2, math.pi, 3 * math.pi / 2, 2 * math.pi])
            ax.set_yticklabels(["0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$", r"$2\pi$"])
            ax.set_ylabel(r"impact phase $\omega t$ mod $2\pi$ [rad]")
        else:
            if a.vlog:
                ax.set_yscale("log")
                ax.set_ylabel(r"$|\dot y_{rel}|$ before impact [m/s]")
            else:
                ax.set_ylabel(r"relative velocity $\dot y_{rel}$ before impact [m/s]")
        ax.grid(alpha=0.3)
    handles = [Line2D([], [], marker="o", ls="none", color=FOOT_COLOURS[f % len(FOOT_COLOURS)] if f >= 0 else "k",
                      label=f"foot {f}" if f >= 0 else "foot ?") for f in feet]
    axs[0].legend(handles=handles, loc="upper right", fontsize=8, framealpha=0.8)

    # class strip
    strip = axs[-1]
    edges = np.array(uniq, dtype=float)
    if len(edges) > 1:
        if xlog:
            le = np.log(edges)
            mid = np.exp((le[:-1] + le[1:]) / 2)
            lo, hi = edges[0] ** 2 / mid[0], edges[-1] ** 2 / mid[-1]
        else:
            mid = (edges[:-1] + edges[1:]) / 2
            lo, hi = 2 * edges[0] - mid[0], 2 * edges[-1] - mid[-1]
        bounds = np.concatenate([[lo], mid, [hi]])
    else:
        w = abs(edges[0]) * 0.05 or 0.5
        bounds = np.array([edges[0] - w, edges[0] + w])
    present = []
    last = None
    for i, v in enumerate(uniq):
        c, P, K = per_value[v]
        strip.axvspan(bounds[i], bounds[i + 1], color=CLASS_COLOURS.get(c, gc.UNKNOWN_CLASS_COLOUR), lw=0)
        if c not in present:
            present.append(c)
        label = f"{P}/{K}" if c == "periodic" else None
        if label and label != last and len(uniq) <= 400:
            strip.annotate(label, ((bounds[i] + bounds[i + 1]) / 2 if not xlog else math.sqrt(bounds[i] * bounds[i + 1]), 0.5),
                           ha="left", va="center", fontsize=6, rotation=90)
        last = label
    strip.set_yticks([])
    strip.set_ylabel("class", rotation=0, ha="right", va="center")
    strip.legend(handles=[Patch(color=CLASS_COLOURS.get(c, gc.UNKNOWN_CLASS_COLOUR), label=c) for c in present],
                 loc="lower right", bbox_to_anchor=(1.0, 1.02), ncol=len(present), fontsize=8, frameon=False)
    if xlog:
        for ax in axs:
            ax.set_xscale("log")
    strip.set_xlim(bounds[0], bounds[-1])
    strip.set_xlabel(gc.label(key) if key else "varied value (gallop orbit --vary KEY)")
    sub = "" if a.title else gc.provenance_subtitle(meta)
    fig.suptitle(a.title or f"{os.path.basename(a.csv)}: {len(uniq)} values, {n} section points" +
                 (f"\n{sub}" if sub else ""))
    fig.tight_layout()
    gc.save_figure(fig, a.out, a.dpi, PROG)
    return 0


if __name__ == "__main__":
    sys.exit(main())
