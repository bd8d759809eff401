"""What every figure shares: matplotlib without a display, the palettes, axis labels
with units (lengths in mm), cell edges, marks, the study title and provenance subtitle,
--slice of a multi-axis sweep, the command-line options of a figure, --describe and
writing the PNG."""
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402,F401  (the plots take pyplot from here)
import numpy as np  # noqa: E402

from .gallop import ROOT, column_unit, unit_of  # noqa: E402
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
    "load.force": r"load $F$ against +x",
    "feet.positions": "foot position",
    "feet.fractions": "foot position / length",
    "friction.coefficient": r"friction coefficient $\mu$",
    "init.velocity": "release velocity",
    "init.phase": "release drive phase",
}

# One palette for the motion classes, used by every figure (map, orbit strip, one-axis
# strips), and a separate one for P/K values and feet that shares no hue with it: the
# classes are greens, oranges, reds, pink, sand and black; P/K values blues, yellows and
# slates. A colour means one thing in every panel of every figure. (The basin maps'
# attractor palette is their own: there a colour names one attractor.)
CLASS_ORDER = ["periodic", "periodic, sticks", "permanent_contact", "resting", "quasiperiodic", "chaotic", "aperiodic", "unsettled",
               "out_of_model", "failed"]
CLASS_COLOURS = {
    "periodic": "#009E73",       # bluish green: pure flight and impacts
    "periodic, sticks": "#7FD4B0",  # light green: a foot sticks on the orbit (the body rides the floor)
    "permanent_contact": "#56B870",  # mid green: the feet never leave a compliant floor, riding the drive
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


def split_element(key, component=None):
    """'feet.positions[1]' -> ('feet.positions', 1); a plain key keeps `component`."""
    m = re.fullmatch(r"(.+)\[(\d+)\]", key)
    return (m.group(1), int(m.group(2))) if m and component is None else (key, component)


def display_scale(key):
    """(factor, unit) an axis of design key `key` is drawn with: lengths (m) in mm, else
    the key's unit from `gallop params --json` ('' when unknown)."""
    unit = unit_of(key)
    if unit == "m":
        return 1e3, "mm"
    return 1.0, unit


def with_unit(text, unit):
    """'text [unit]' ('1' and '-' are dimensionless: '[-]'), the unit in mathtext."""
    if unit in ("1", "-"):
        return f"{text} [-]"
    return f"{text} [{mathtext_unit(unit)}]" if unit else text


def label(key, unit=None, component=None):
    """Axis label of a design key: 'name (key) [unit]', the name and unit in mathtext
    (unit: the drawn one, e.g. mm; default the key's). An element of feet.positions is
    'foot i position x_i'."""
    key, component = split_element(key, component)
    unit = display_scale(key)[1] if unit is None else unit
    name = NAMES.get(key)
    text = key if component is None else f"{key}[{component}]"
    if key == "feet.positions" and component is not None:
        name = f"foot {component} position $x_{component}$"
    if name:
        text = f"{name} ({text})"
    return with_unit(text, unit)


# Plain-words names of result columns for value labels (colour bars, y axes).
COLUMN_NAMES = {
    "speed_m_s": "mean forward speed (+x)",
    "periodic_fraction": "share of release states reaching a periodic motion",
    "output_power_w": "output power F v",
}


def column_label(name, text=None):
    """Label of a result column: 'text (column) [unit]', the unit from `gallop columns`."""
    return with_unit(f"{text or COLUMN_NAMES.get(name, name)} ({name})", column_unit(name))


def study_description(meta, csv_path, axes):
    """The study's description: the CSV's `# description:` line, else the `description`
    of the study file the `# study=` line names (beside the CSV or in studies/) when that
    file's axes are the CSV's; None when neither."""
    if meta.get("description"):
        return meta["description"]
    name = meta.get("study")
    if not name:
        return None
    try:
        import tomllib
    except ImportError:
        return None
    for d in (os.path.dirname(os.path.abspath(csv_path)), os.path.join(ROOT, "studies")):
        path = os.path.join(d, name)
        try:
            with open(path, "rb") as f:
                study = tomllib.load(f)
        except (OSError, ValueError):
            continue
        keys = [a.get("key") for a in study.get("axes", []) if isinstance(a, dict)]
        if keys == list(axes) and isinstance(study.get("description"), str):
            return study["description"]
    return None


def study_title(meta, csv_path, axes, what=""):
    """A figure's title from its study, never a path: the study's description and file
    name (the `# study=` note), else the CSV's file name; `what` after a colon."""
    name = meta.get("study") or os.path.basename(csv_path)
    desc = study_description(meta, csv_path, axes)
    head = f"{desc} ({name})" if desc else name
    return f"{head}: {what}" if what else head


def add_slice_arg(p):
    p.add_argument("--slice", action="append", default=[], metavar="KEY=VALUE",
                   help="keep the points of axis KEY at the grid value nearest VALUE (in the CSV's units, SI); "
                        "repeatable: a sweep of more axes than the plot draws needs one per extra axis")


def sliced_numeric_axes(prog, path, axes, rows, slices, plot):
    """apply_slices down to one or two axes, each numeric; one line naming the cause otherwise."""
    axes, rows, taken = apply_slices(prog, path, axes, rows, slices, 2)
    if not axes:
        fail(prog, f"{path}: every axis sliced; a {plot} plot needs one or two left")
    for key in axes:
        try:
            [float(r[key]) for r in rows]
        except ValueError:
            fail(prog, f"{path}: axis {key} is not numeric (a {plot} plot needs numeric axes)")
    return axes, rows, taken


def apply_slices(prog, path, axes, rows, slices, most):
    """(axes left, rows kept, [(key, value taken)]) after each --slice KEY=VALUE (the grid
    value nearest VALUE, said on stderr); fails naming the axes when more than `most` are
    left, or naming the option when it is not KEY=VALUE of an axis."""
    taken = []
    for s in slices:
        key, sep, want = s.partition("=")
        if not sep or not key or not want:
            fail(prog, f"--slice {s}: expected KEY=VALUE with KEY one of the axes ({', '.join(axes)})")
        if key not in axes:
            fail(prog, f"--slice {s}: {key} is not an axis of {path} left to slice (axes: {', '.join(axes)})")
        texts = list(dict.fromkeys(r[key] for r in rows))
        try:
            target = float(want)
            values = {t: float(t) for t in texts}
            pick = min(texts, key=lambda t: (abs(values[t] - target), values[t]))
            rows = [r for r in rows if float(r[key]) == values[pick]]
            shown = f"{values[pick]:.10g}"
            span = f"{len(texts)} values, {min(values.values()):g} .. {max(values.values()):g}"
        except ValueError:  # a string axis (floor.material): the value itself
            if want not in texts:
                fail(prog, f"--slice {s}: {key} has no value {want} (values: {', '.join(texts)})")
            pick, shown, span = want, want, f"{len(texts)} values"
            rows = [r for r in rows if r[key] == pick]
        print(f"{prog}: --slice {s}: took the nearest grid value {key}={shown} (of {span})", file=sys.stderr)
        axes = [a for a in axes if a != key]
        taken.append((key, pick))
    if len(axes) > most:
        fail(prog, f"{path}: {len(axes)} axes ({', '.join(axes)}); this plot draws at most {most}: "
                   f"choose the others with --slice KEY=VALUE")
    return axes, rows, taken


def slice_text(taken):
    """The slices of a figure, for its title: 'key = value unit, ...' (lengths in mm)."""
    parts = []
    for key, value in taken:
        try:
            fac, unit = display_scale(key)
            parts.append(f"{key} = {float(value) * fac:g} {unit if unit not in ('-', '1') else ''}".rstrip())
        except ValueError:
            parts.append(f"{key} = {value}")
    return ", ".join(parts)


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
    """The options every figure takes: --out PNG, --title, --dpi, --describe; optionally
    --mark (repeatable) and --swap."""
    p.add_argument("--out", default=None, help="PNG to write (required unless --describe)")
    p.add_argument("--describe", action="store_true",
                   help="print the figure's title, axis labels and scales and its legends (entries, colours, "
                        "whether they sit outside the data) as JSON on stdout")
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
    """--log-x (alone: yes) or --logx yes|no|auto: a log axis only when asked (auto: when
    its values are log-spaced); default linear."""
    p.add_argument(f"--log-{axis}", f"--log{axis}", dest=f"log{axis}", nargs="?", const="yes",
                   choices=["auto", "yes", "no"], default="no",
                   help=f"{axis} axis on a log scale (alone or yes; auto: when its values are log-spaced; default no)")


def check_out(prog, a):
    """--out is required unless --describe."""
    if not a.out and not a.describe:
        fail(prog, "--out PNG is required (or --describe)")


def _colour_of(handle):
    from matplotlib.colors import to_hex
    for get in ("get_facecolor", "get_markerfacecolor", "get_color"):
        if hasattr(handle, get):
            c = getattr(handle, get)()
            try:
                if hasattr(c, "__len__") and len(c) and not isinstance(c, str) and hasattr(c[0], "__len__"):
                    c = c[0]
                return to_hex(c, keep_alpha=False)
            except (ValueError, TypeError, IndexError):
                continue
    return None


def describe(fig):
    """What a reader sees of a figure, as a dict: its title, each axes' title, labels and
    scales, and each legend's entries and colours, and whether it sits outside every
    data axes (its drawn box overlaps none of them)."""
    fig.canvas.draw()
    renderer = fig.canvas.get_renderer()
    data_axes = [ax for ax in fig.axes if ax.get_label() != "<colorbar>" and ax.axison]
    boxes = [ax.get_window_extent(renderer) for ax in data_axes]
    out = {"title": fig._suptitle.get_text() if fig._suptitle else "", "axes": [], "legends": []}
    for ax in fig.axes:
        entry = {"title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                 "xscale": ax.get_xscale(), "yscale": ax.get_yscale(), "colorbar": ax.get_label() == "<colorbar>"}
        for child in ax.get_children():  # secondary axes (a Gamma scale)
            if child.__class__.__name__ == "SecondaryAxis":
                entry.setdefault("secondary", []).append(child.get_xlabel() or child.get_ylabel())
        out["axes"].append(entry)
        if not out["title"] and ax.get_title():
            out["title"] = ax.get_title()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend()] + list(fig.legends)
    for leg in legends:
        box = leg.get_window_extent(renderer)
        handles = getattr(leg, "legend_handles", None) or getattr(leg, "legendHandles", [])
        out["legends"].append({
            "labels": [t.get_text() for t in leg.get_texts()],
            "colours": [_colour_of(h) for h in handles],
            "outside": not any(box.overlaps(b) for b in boxes)})
    return out


def finish(fig, a, prog, pad_inches=0.15):
    """--describe: the figure's description as JSON on stdout; --out: the file."""
    if a.out:
        save_figure(fig, a.out, a.dpi, prog, pad_inches=pad_inches)
    if a.describe:
        print(json.dumps(describe(fig), indent=1))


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
