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

import numpy as np
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from . import figure as fg
from . import readers as rd
from .figure import FOOT_COLOURS, class_colour, plt  # the feet's colours share no hue with the class strip's

PROG = "tools/plot orbit"


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="gallop orbit CSV")
    fg.add_figure_args(p)
    p.add_argument("--key", default=None, help="the varied design key, for the x label")
    p.add_argument("--panels", default="phase,velocity", help="phase, velocity or both (default phase,velocity)")
    fg.add_log_arg(p, "x")
    p.add_argument("--vlog", action="store_true", help="velocity panel: |velocity| on a log scale")
    p.add_argument("--size", type=float, default=None, help="marker size (default from the point count)")
    a = p.parse_args(argv)
    fg.check_out(PROG, a)
    panels = [x.strip() for x in a.panels.split(",") if x.strip()]
    if not panels or any(x not in ("phase", "velocity") for x in panels):
        rd.fail(PROG, f"--panels {a.panels}: expected phase, velocity or phase,velocity")

    try:
        meta, header, rows = rd.read_orbit(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    key = a.key or meta.get("vary") or meta.get("key")
    if key and "=" in key:
        key = key.split("=", 1)[0]
    try:
        value = np.array([float(r["value"]) for r in rows])
        phase = np.array([rd.to_float(r["phase"]) for r in rows])
        vel = np.array([rd.to_float(r["velocity"]) for r in rows])
        foot = np.array([int(r["foot"]) if r["foot"] != "" else -1 for r in rows])
    except ValueError as e:
        rd.fail(PROG, f"{a.csv}: a value, phase, velocity or foot field is not a number ({e})")

    uniq = sorted(set(value.tolist()))
    if not uniq:
        rd.fail(PROG, f"{a.csv}: no data rows")
    xlog = fg.log_axis(a.logx, uniq)
    if xlog and uniq[0] <= 0:
        rd.fail(PROG, f"{a.csv}: --logx needs positive values")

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
    bounds = fg.cell_edges(uniq, xlog)
    present = []
    last = None
    for i, v in enumerate(uniq):
        c, P, K = per_value[v]
        strip.axvspan(bounds[i], bounds[i + 1], color=class_colour(c), lw=0)
        if c not in present:
            present.append(c)
        label = f"{P}/{K}" if c == "periodic" else None
        if label and label != last and len(uniq) <= 400:
            strip.annotate(label, ((bounds[i] + bounds[i + 1]) / 2 if not xlog else math.sqrt(bounds[i] * bounds[i + 1]), 0.5),
                           ha="left", va="center", fontsize=6, rotation=90)
        last = label
    strip.set_yticks([])
    strip.set_ylabel("class", rotation=0, ha="right", va="center")
    strip.legend(handles=[Patch(color=class_colour(c), label=c) for c in present],
                 loc="lower right", bbox_to_anchor=(1.0, 1.02), ncol=len(present), fontsize=8, frameon=False)
    if xlog:
        for ax in axs:
            ax.set_xscale("log")
    strip.set_xlim(bounds[0], bounds[-1])
    strip.set_xlabel(fg.label(key) if key else "varied value (gallop orbit --vary KEY)")
    sub = "" if a.title else fg.provenance_subtitle(meta)
    fig.suptitle(a.title or f"{os.path.basename(a.csv)}: {len(uniq)} values, {n} section points" +
                 (f"\n{sub}" if sub else ""))
    fig.tight_layout()
    fg.finish(fig, a, PROG)
    return 0

