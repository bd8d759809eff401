"""Impact-map (Poincare) section from `gallop simulate --section FILE.csv`.

    tools/plot section CSV [CSV...] --out PNG [--title TEXT]... [--vlog] [--columns N]

The CSV has the header `cycle,phase,velocity,foot,kind`: one row per kept section
point (impacts, chatter-to-stick, lift-offs), `phase` omega t in [0, 2 pi),
`velocity` the relative velocity of the foot before the event (m/s, negative on
approach), `foot` counted from 0. Each panel plots the phase mod 2 pi against the
impact speed |velocity|, coloured by foot (non-impact events as crosses). A periodic
motion is a few points; a chaotic one a cloud. Several CSVs make a grid of panels,
each titled by the matching --title (default: the file name and the non-default
design keys from its `# non_default:` header line).
"""
import argparse
import math
import os

from . import figure as fg
from . import readers as rd
from .figure import FOOT_COLOURS, plt

PROG = "tools/plot section"
MARKERS = {"impact": "o", "stick": "x", "liftoff": "+"}


def panel(ax, pts, title, vlog):
    feet = sorted({p["foot"] for p in pts})
    kinds = sorted({p["kind"] for p in pts}, key=lambda k: (k != "impact", k))
    for foot in feet:
        for kind in kinds:
            sel = [p for p in pts if p["foot"] == foot and p["kind"] == kind]
            if not sel:
                continue
            speed = [abs(p["velocity"]) for p in sel]
            if vlog:
                speed = [max(s, 1e-12) for s in speed]
            ax.scatter([p["phase"] % (2 * math.pi) for p in sel], speed, s=4 if kind == "impact" else 14,
                       marker=MARKERS.get(kind, "s"), color=FOOT_COLOURS[foot % len(FOOT_COLOURS)], alpha=0.7,
                       linewidths=0.8, label=f"foot {foot}" + ("" if kind == "impact" else f" {kind}"))
    ax.set_xlim(0, 2 * math.pi)
    ax.set_xticks([0, math.pi / 2, math.pi, 3 * math.pi / 2, 2 * math.pi])
    ax.set_xticklabels(["0", r"$\pi/2$", r"$\pi$", r"$3\pi/2$", r"$2\pi$"])
    ax.set_xlabel(r"impact phase $\omega t$ mod $2\pi$ [rad]")
    ax.set_ylabel(r"impact speed $|\dot y_{rel}|$ [m/s]")
    if vlog:
        ax.set_yscale("log")
    ax.set_title(f"{title}  ({len(pts)} points)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, markerscale=2, loc="upper right", framealpha=0.85)


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+", help="section CSV(s) from gallop simulate --section")
    fg.add_figure_args(ap, titles=True)
    ap.add_argument("--vlog", action="store_true", help="impact speed on a log scale")
    ap.add_argument("--columns", type=int, default=0, help="panels per row (default: up to 3)")
    a = ap.parse_args(argv)
    fg.check_out(PROG, a)
    if a.title and len(a.title) != len(a.csv):
        rd.fail(PROG, f"--title: given {len(a.title)} times for {len(a.csv)} CSV files")
    if not a.out.endswith(".png"):
        rd.fail(PROG, f"--out {a.out}: must be a .png file")
    out_dir = os.path.dirname(os.path.abspath(a.out))
    if not os.path.isdir(out_dir) or not os.access(out_dir, os.W_OK):
        rd.fail(PROG, f"--out {a.out}: directory is not writable")
    sections = []
    for path in a.csv:
        try:
            sections.append(rd.read_section(path))
        except rd.InputError as e:
            rd.fail(PROG, str(e))
    n = len(sections)
    cols = a.columns if a.columns > 0 else min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.8 * rows), squeeze=False)
    for k, (meta, pts) in enumerate(sections):
        ax = axes[k // cols][k % cols]
        keys = meta.get("non_default", "")
        title = a.title[k] if a.title else os.path.basename(a.csv[k]) + (f"\n{keys}" if keys else "")
        if not pts:
            ax.set_title(f"{title} (empty)")
            continue
        panel(ax, pts, title, a.vlog)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.tight_layout()
    fg.finish(fig, a, PROG)
    return 0
