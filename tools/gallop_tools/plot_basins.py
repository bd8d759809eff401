"""Plot a `gallop basins` CSV.

  tools/plot basins BASINS.csv --out basins.png [--title T]

A census CSV (one row per release state: index,<keys...>,attractor,class,period,
cycles,sticks) gives the basin map: each release state coloured by its attractor,
over the two release keys of a grid (or a scatter of random samples; one key: a strip).
A --vary CSV (value,branch,class,...,fraction,...) gives the basin-fraction diagram:
each attractor branch's share of the release states, stacked, over the parameter. A
sweep CSV of a study with a [basins] table gives its periodic_fraction over the two axes
(a sweep of more axes: --slice KEY=VALUE per extra axis, the nearest grid value taken
and named on stderr; refused without). Axes are linear unless --log-x / --log-y;
lengths in mm, each label with its unit; legends outside the data; --describe prints
title, labels and legends as JSON.
The attractor palette is categorical and deliberately not the class palette of
`tools/plot map`: here a colour names one attractor, not a kind of motion.
"""
import argparse

from matplotlib.colors import ListedColormap

from . import figure as fg
from . import readers as rd
from .figure import plt

PROG = "tools/plot basins"
PAD_INCHES = 0.1  # these figures' margin (the others': 0.15)

# Categorical (Okabe-Ito, then Paul Tol's muted, bright and light sets): 32 attractors
# before a colour repeats.
PALETTE = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442", "#000000",
           "#332288", "#88CCEE", "#44AA99", "#117733", "#999933", "#DDCC77", "#CC6677", "#882255",
           "#AA4499", "#6699CC", "#997700", "#EE99AA", "#004488", "#BB5566", "#DDAA33", "#666666",
           "#77AADD", "#EE8866", "#AAAA00", "#BBCCEE", "#225522", "#FFAABB", "#99DDFF", "#44BB99"]


def attractor_name(r):
    text = r["class"]
    if r["class"] == "periodic":
        text += " %s/%s" % (r["period"], r["cycles"])
        if r.get("sticks") == "true":
            text += " sticks"
    return text


def footnote(fig, text):
    if text:
        fig.text(0.01, 0.01, text, fontsize=6, color="0.4")


def scaled(key, rows):
    """(values of `key` per row in drawn units, its axis label)."""
    fac, unit = fg.display_scale(key)
    return [float(r[key]) * fac for r in rows], fg.label(key, unit=unit)


def census_map(meta, fields, rows, title, a):
    keys = fields[1:fields.index("attractor")]
    ids = [int(r["attractor"]) for r in rows]
    names = {}
    for r in rows:
        names.setdefault(int(r["attractor"]), attractor_name(r))
    count = {i: ids.count(i) for i in names}
    n = max(names) + 1
    cmap = ListedColormap([PALETTE[i % len(PALETTE)] for i in range(n)])
    fig, ax = plt.subplots(figsize=(7, 5))
    x, xlabel = scaled(keys[0], rows)
    if len(keys) >= 2:
        y, ylabel = scaled(keys[1], rows)
        ax.scatter(x, y, c=ids, cmap=cmap, vmin=-0.5, vmax=n - 0.5, s=max(4, 9000 / max(len(rows), 1)), marker="s",
                   linewidths=0)
        ax.set_ylabel(ylabel)
        if fg.log_axis(a.logy, y):
            ax.set_yscale("log")
    else:
        ax.scatter(x, [0] * len(x), c=ids, cmap=cmap, vmin=-0.5, vmax=n - 0.5, s=40, marker="s")
        ax.set_yticks([])
    ax.set_xlabel(xlabel)
    if fg.log_axis(a.logx, x):
        ax.set_xscale("log")
    handles = [plt.Line2D([], [], marker="s", linestyle="", color=PALETTE[i % len(PALETTE)],
                          label="%d: %s (%.1f %%)" % (i, names[i], 100.0 * count[i] / len(rows)))
               for i in sorted(names)]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8, frameon=False)
    ax.set_title(title or "attractor of each release state", fontsize=10)
    footnote(fig, meta.get("non_default", ""))
    return fig


def fraction_diagram(meta, rows, title, a):
    values = []
    for r in rows:
        if r["value"] not in values:
            values.append(r["value"])
    branches, names, periods = [], {}, {}
    for r in rows:
        b = int(r["branch"])
        periods.setdefault(b, set()).add(int(r["period"]))
        if b not in names:
            branches.append(b)
            names[b] = attractor_name(r)
    for b in branches:  # a sticking orbit's P (its chatter count) may change along the branch
        if len(periods[b]) > 1:
            r = next(x for x in rows if int(x["branch"]) == b)
            names[b] = "periodic %d-%d/%s%s" % (min(periods[b]), max(periods[b]), r["cycles"],
                                                " sticks" if r.get("sticks") == "true" else "")
    share = {b: [0.0] * len(values) for b in branches}
    for r in rows:
        share[int(r["branch"])][values.index(r["value"])] = float(r["fraction"])
    key = meta.get("vary", "value").split("=", 1)[0]
    fac, unit = fg.display_scale(key)
    x = [float(v) * fac for v in values]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.stackplot(x, [share[b] for b in branches], colors=[PALETTE[b % len(PALETTE)] for b in branches],
                 labels=["%d: %s" % (b, names[b]) for b in branches], step=None)
    ax.set_xlabel(fg.label(key, unit=unit) if key != "value" else "varied value")
    ax.set_ylabel("share of release states [-]")
    ax.set_ylim(0, 1)
    ax.set_xlim(min(x), max(x))
    if fg.log_axis(a.logx, x):
        ax.set_xscale("log")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8, frameon=False)
    ax.set_title(title or "basin fractions, attractors followed over the parameter", fontsize=10)
    footnote(fig, meta.get("non_default", ""))
    return fig


def sweep_fraction_map(meta, fields, rows, title, a):
    """A sweep CSV with [basins] columns: periodic_fraction over its two axes (after --slice)."""
    csv_keys = fields[1:fields.index("class")]
    keys, rows, taken = fg.apply_slices(PROG, a.csv, csv_keys, rows, a.slice, 2)
    if len(keys) != 2:
        rd.fail(PROG, "%s: a [basins] sweep map needs two axes (%d left: %s)" % (a.csv, len(keys), ", ".join(keys)))
    (xfac, xunit), (yfac, yunit) = fg.display_scale(keys[0]), fg.display_scale(keys[1])
    xs = sorted({float(r[keys[0]]) for r in rows})
    ys = sorted({float(r[keys[1]]) for r in rows})
    grid = [[float("nan")] * len(xs) for _ in ys]
    for r in rows:
        if r["class"] == "failed" or r["periodic_fraction"] == "":
            continue
        grid[ys.index(float(r[keys[1]]))][xs.index(float(r[keys[0]]))] = float(r["periodic_fraction"])
    logx, logy = fg.log_axis(a.logx, xs), fg.log_axis(a.logy, ys)
    if (logx and xs[0] <= 0) or (logy and ys[0] <= 0):
        rd.fail(PROG, f"{a.csv}: a log axis needs positive values")
    fig, ax = plt.subplots(figsize=(7, 4.5))
    mesh = ax.pcolormesh(fg.cell_edges(xs, logx) * xfac, fg.cell_edges(ys, logy) * yfac, grid, cmap="viridis",
                         vmin=0, vmax=1, shading="flat")
    if logx:
        ax.set_xscale("log")
    if logy:
        ax.set_yscale("log")
    ax.set_xlabel(fg.label(keys[0], unit=xunit))
    ax.set_ylabel(fg.label(keys[1], unit=yunit))
    fig.colorbar(mesh, ax=ax, label=fg.column_label("periodic_fraction", "share of releases reaching a periodic motion"))
    at = f" at {fg.slice_text(taken)}" if taken else ""
    ax.set_title(title or fg.study_title(meta, a.csv, csv_keys, f"periodic share over release states{at}"),
                 fontsize=10)
    if "basins" in meta:
        footnote(fig, f"basins: {meta['basins']}")
    return fig


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    p.add_argument("csv")
    fg.add_figure_args(p, dpi=150)
    fg.add_log_arg(p, "x")
    fg.add_log_arg(p, "y")
    fg.add_slice_arg(p)
    a = p.parse_args(argv)
    fg.check_out(PROG, a)
    try:
        kind, meta, fields, rows = rd.read_basins(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    if not rows:
        rd.fail(PROG, "%s: no rows" % a.csv)
    if a.slice and kind != "sweep":
        rd.fail(PROG, f"--slice: {a.csv} is a basins {kind} CSV, not a sweep (nothing to slice)")
    if kind == "fractions":
        fig = fraction_diagram(meta, rows, a.title, a)
    elif kind == "sweep":
        fig = sweep_fraction_map(meta, fields, rows, a.title, a)
    else:
        fig = census_map(meta, fields, rows, a.title, a)
    fg.finish(fig, a, PROG, pad_inches=PAD_INCHES)
    return 0
