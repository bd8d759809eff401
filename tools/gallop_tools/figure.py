"""What every figure shares: matplotlib without a display, the palettes, axis labels,
cell edges, marks, the provenance subtitle, the command-line options of a figure and
writing the PNG."""
import math
import os
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (the plots take pyplot from here)
import numpy as np  # noqa: E402

from .gallop import unit_of  # noqa: E402
from .readers import fail  # noqa: E402

# Plain-words names (with their mathtext symbol) shown before the key in axis labels.
NAMES = {
    "table.gamma": r"table acceleration $\Gamma$",
    "table.frequency": r"table frequency $f$",
    "contact.restitution": r"restitution $e$",
    "contact.stiffness": r"Hertz stiffness $K$",
    "drive.voltage": r"drive voltage $V$",
    "drive.frequency": r"drive frequency $f$",
    "drive.amplitude_scale": "amplitude scale",
    "stator.length": r"stator length $L$",
    "damping.zeta": r"modal damping $\zeta$",
    "init.height": "release height",
    "feet.positions": "foot position",
    "feet.fractions": "foot position / length",
}

# One palette for the motion classes, used by every figure (map, orbit strip, one-axis
# strips), and a separate one for P/K values and feet that shares no hue with it: the
# classes are greens, oranges, reds, pink, sand and black; P/K values blues, yellows and
# slates. A colour means one thing in every panel of every figure. (The basin maps'
# attractor palette is their own: there a colour names one attractor.)
CLASS_ORDER = ["periodic", "periodic, sticks", "resting", "quasiperiodic", "chaotic", "aperiodic", "unsettled",
               "out_of_model", "failed"]
CLASS_COLOURS = {
    "periodic": "#009E73",       # bluish green: pure flight and impacts
    "periodic, sticks": "#7FD4B0",  # light green: a foot sticks on the orbit (the body rides the floor)
    "resting": "#D8C8A0",        # sand
    "quasiperiodic": "#E69F00",  # orange
    "chaotic": "#D55E00",        # vermillion
    "aperiodic": "#8B5A2B",      # brown
    "unsettled": "#CC79A7",      # reddish purple
    "out_of_model": "#000000",   # pitch past the small-angle bound: not a crawler's motion
    "failed": "#FF00FF",
}
UNKNOWN_CLASS_COLOUR = "#BBBBBB"
PERIOD_COLOURS = ["#08306B", "#2171B5", "#6BAED6", "#C6DBEF", "#F0E442",
                  "#B59F00", "#FFF7B0", "#3F4A7A", "#00CFFF", "#9FB3C8"]
OTHER_PERIODIC = "#8C8C8C"
NOT_PERIODIC = "#EEEEEE"
FOOT_COLOURS = ["#2171B5", "#B59F00", "#3F4A7A", "#6BAED6"]


def class_colour(c):
    return CLASS_COLOURS.get(c, UNKNOWN_CLASS_COLOUR)


def mathtext_unit(unit):
    """'kg/m^3' -> 'kg/m$^{3}$' (matplotlib mathtext superscripts)."""
    return re.sub(r"\^([-0-9.]+)", r"$^{\1}$", unit)


def label(key, unit=None, component=None):
    """Axis label: 'name (key) [unit]', the name and unit in mathtext."""
    unit = unit_of(key) if unit is None else unit
    name = NAMES.get(key)
    text = key if component is None else f"{key}[{component}]"
    if name:
        text = f"{name} ({text})"
    if unit and unit != "-":
        text += f" [{mathtext_unit(unit)}]"
    return text


def provenance_subtitle(meta, width=110):
    """One line for a figure: the non-default (or fixed) keys and the gallop version."""
    keys = meta.get("non_default") or meta.get("fixed") or ""
    parts = []
    if keys:
        parts.append(keys if len(keys) <= width else keys[:width - 3] + "...")
    if meta.get("version"):
        parts.append(f"gallop {meta['version']}")
    return "; ".join(parts)


def is_log_spaced(values):
    """True when sorted distinct positive values have a constant ratio (>= 3 of them)
    and not a constant difference."""
    v = sorted(set(values))
    if len(v) < 3 or v[0] <= 0:
        return False
    ratios = [b / a for a, b in zip(v, v[1:])]
    diffs = [b - a for a, b in zip(v, v[1:])]
    const_ratio = max(ratios) - min(ratios) <= 1e-6 * max(ratios)
    const_diff = max(diffs) - min(diffs) <= 1e-6 * max(abs(d) for d in diffs)
    return const_ratio and not const_diff


def log_axis(choice, values):
    """Whether an axis of these values is drawn on a log scale: --logx/--logy yes, no or
    auto (auto: log-spaced values)."""
    return choice == "yes" or (choice == "auto" and is_log_spaced(values))


def cell_edges(values, log):
    """Edges of the cells centred on sorted values: midpoints (geometric on a log axis),
    the outer cells as wide as their neighbours; one value gets a cell of +-5 %."""
    v = np.asarray(values, dtype=float)
    if len(v) == 1:
        w = abs(v[0]) * 0.05 or 0.5
        return np.array([v[0] / 1.1, v[0] * 1.1]) if log else np.array([v[0] - w, v[0] + w])
    if log:
        lv = np.log(v)
        mid = (lv[:-1] + lv[1:]) / 2
        return np.exp(np.concatenate([[2 * lv[0] - mid[0]], mid, [2 * lv[-1] - mid[-1]]]))
    mid = (v[:-1] + v[1:]) / 2
    return np.concatenate([[2 * v[0] - mid[0]], mid, [2 * v[-1] - mid[-1]]])


def axis_fraction(v, lo, hi, log):
    """Where v sits between lo and hi, 0 to 1 (on a log axis, in log)."""
    if log:
        return math.log(v / lo) / math.log(hi / lo)
    return (v - lo) / (hi - lo or 1)


def parse_mark(prog, text):
    """(x, y, label or None) of a --mark X,Y[,LABEL]; fails naming the option otherwise."""
    parts = text.split(",", 2)
    try:
        return float(parts[0]), float(parts[1]), (parts[2] if len(parts) > 2 else None)
    except (ValueError, IndexError):
        fail(prog, f"--mark {text}: expected X,Y[,LABEL]")


def draw_mark(ax, x, y, text, fx, fy=0.0):
    """A --mark: a star at (x, y), not clipped (a mark on the frame is drawn whole), and
    its label beside it: to the left when fx (its place along x, 0-1) is in the right
    quarter, below when fy is in the top 15 %."""
    ax.plot([x], [y], marker="*", ms=15, mfc="#FFE600", mec="k", mew=1.0, ls="none", clip_on=False, zorder=10)
    if text is None:
        return
    left = fx > 0.75
    ax.annotate(text, (x, y), xytext=(-10 if left else 10, -18 if fy > 0.85 else 10), textcoords="offset points",
                ha="right" if left else "left", annotation_clip=False, fontsize=9, zorder=11,
                bbox=dict(boxstyle="round,pad=0.2", fc="w", ec="k", alpha=0.85))


def add_figure_args(p, dpi=160, titles=False, mark=False, swap=False):
    """The options every figure takes: --out PNG, --title, --dpi; optionally --mark
    (repeatable) and --swap."""
    p.add_argument("--out", required=True, help="PNG to write")
    if titles:
        p.add_argument("--title", action="append", default=[], help="panel title, once per CSV")
    else:
        p.add_argument("--title", default=None, help="figure title (default: from the CSV)")
    p.add_argument("--dpi", type=int, default=dpi, help=f"resolution of the PNG (default {dpi})")
    if mark:
        p.add_argument("--mark", action="append", default=[], metavar="X,Y[,LABEL]",
                       help="mark a point (axis units of the CSV, SI); repeatable")
    if swap:
        p.add_argument("--swap", action="store_true", help="first axis on y, second on x")


def add_log_arg(p, axis):
    p.add_argument(f"--log{axis}", choices=["auto", "yes", "no"], default="auto",
                   help=f"{axis} axis on a log scale (auto: when its values are log-spaced)")


def save_figure(fig, path, dpi, prog, pad_inches=0.15):
    """Write a figure (its format from the name's extension, else PNG), replacing the file
    only when the new one is complete; fails with one line naming the file."""
    fmt = os.path.splitext(path)[1][1:].lower() or "png"
    tmp = f"{path}.partial"
    try:
        fig.savefig(tmp, format=fmt, dpi=dpi, bbox_inches="tight", pad_inches=pad_inches)
        os.replace(tmp, path)
    except (OSError, ValueError) as e:
        if os.path.exists(tmp):
            os.remove(tmp)
        fail(prog, f"{path}: cannot write ({getattr(e, 'strerror', None) or e})")
