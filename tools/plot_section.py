#!/usr/bin/env python3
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
import csv
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gallop_csv as gc  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PROG = "plot_section"
FOOT_COLOURS = gc.FOOT_COLOURS


def fail(msg):
    print(f"{PROG}: {msg}", file=sys.stderr)
    sys.exit(2)


def read_section(path):
    try:
        f = open(path, newline="")
    except OSError as e:
        fail(f"{path}: cannot be read ({e.strerror})")
    with f:
        all_lines = list(f)
    lines = [ln for ln in all_lines if not ln.startswith("#")]
    read_section.keys[path] = next((ln.split(":", 1)[1].strip() for ln in all_lines
                                    if ln.startswith("# non_default:")), "")
    reader = csv.DictReader(lines)
    need = {"phase", "velocity", "foot", "kind"}
    if reader.fieldnames is None or not need.issubset(reader.fieldnames):
        fail(f"{path}:1: header must have the columns cycle,phase,velocity,foot,kind")
    pts = []
    for lineno, r in enumerate(reader, start=2):
        try:
            pts.append((float(r["phase"]) % (2 * math.pi), float(r["velocity"]), int(r["foot"]), r["kind"]))
        except (TypeError, ValueError):
            fail(f"{path}:{lineno}: field phase/velocity/foot is not a number")
    return pts


read_section.keys = {}  # path -> its non-default design keys (from the `#` header)


def panel(ax, pts, title, vlog):
    feet = sorted({p[2] for p in pts})
    kinds = sorted({p[3] for p in pts}, key=lambda k: (k != "impact", k))
    markers = {"impact": "o", "stick": "x", "liftoff": "+"}
    for foot in feet:
        for kind in kinds:
            sel = [p for p in pts if p[2] == foot and p[3] == kind]
            if not sel:
                continue
            speed = [abs(p[1]) for p in sel]
            if vlog:
                speed = [max(s, 1e-12) for s in speed]
            ax.scatter([p[0] for p in sel], speed, s=4 if kind == "impact" else 14, marker=markers.get(kind, "s"),
                       color=FOOT_COLOURS[foot % len(FOOT_COLOURS)], alpha=0.7, linewidths=0.8,
                       label=f"foot {foot}" + ("" if kind == "impact" else f" {kind}"))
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
    ap = argparse.ArgumentParser(prog="tools/plot section", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+", help="section CSV(s) from gallop simulate --section")
    ap.add_argument("--out", required=True, help="output PNG")
    ap.add_argument("--title", action="append", default=[], help="panel title, once per CSV")
    ap.add_argument("--vlog", action="store_true", help="impact speed on a log scale")
    ap.add_argument("--columns", type=int, default=0, help="panels per row (default: up to 3)")
    ap.add_argument("--dpi", type=int, default=160, help="resolution of the PNG (default 160)")
    a = ap.parse_args(argv)
    if a.title and len(a.title) != len(a.csv):
        fail(f"--title: given {len(a.title)} times for {len(a.csv)} CSV files")
    if not a.out.endswith(".png"):
        fail(f"--out {a.out}: must be a .png file")
    out_dir = os.path.dirname(os.path.abspath(a.out))
    if not os.path.isdir(out_dir) or not os.access(out_dir, os.W_OK):
        fail(f"--out {a.out}: directory is not writable")
    sections = [read_section(p) for p in a.csv]
    n = len(sections)
    cols = a.columns if a.columns > 0 else min(n, 3)
    rows = (n + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(4.6 * cols, 3.8 * rows), squeeze=False)
    for k, pts in enumerate(sections):
        ax = axes[k // cols][k % cols]
        keys = read_section.keys.get(a.csv[k], "")
        title = a.title[k] if a.title else os.path.basename(a.csv[k]) + (f"\n{keys}" if keys else "")
        if not pts:
            ax.set_title(f"{title} (empty)")
            continue
        panel(ax, pts, title, a.vlog)
    for k in range(n, rows * cols):
        axes[k // cols][k % cols].axis("off")
    fig.tight_layout()
    tmp = a.out + ".tmp.png"
    fig.savefig(tmp, dpi=a.dpi, bbox_inches="tight", pad_inches=0.15)
    os.replace(tmp, a.out)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
