"""Plot a `gallop basins` CSV.

  tools/plot basins BASINS.csv --out basins.png [--title T]

A census CSV (one row per release state: index,<keys...>,attractor,class,period,
cycles,sticks) gives the basin map: each release state coloured by its attractor,
over the two release keys of a grid (or a scatter of random samples; one key: a strip).
A --vary CSV (value,branch,class,...,fraction,...) gives the basin-fraction diagram:
each attractor branch's share of the release states, stacked, over the parameter. A
sweep CSV of a study with a [basins] table gives its periodic_fraction over the two axes.
The attractor palette is categorical and deliberately not the class palette of
`tools/plot map`: here a colour names one attractor, not a kind of motion.
"""
import argparse
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402

# Categorical (Okabe-Ito, then Paul Tol's muted, bright and light sets): 32 attractors
# before a colour repeats.
PALETTE = ["#0072B2", "#E69F00", "#009E73", "#CC79A7", "#56B4E9", "#D55E00", "#F0E442", "#000000",
           "#332288", "#88CCEE", "#44AA99", "#117733", "#999933", "#DDCC77", "#CC6677", "#882255",
           "#AA4499", "#6699CC", "#997700", "#EE99AA", "#004488", "#BB5566", "#DDAA33", "#666666",
           "#77AADD", "#EE8866", "#AAAA00", "#BBCCEE", "#225522", "#FFAABB", "#99DDFF", "#44BB99"]


def read(path):
    comments, rows = [], []
    with open(path, newline="") as f:
        lines = [l for l in f]
    body = []
    for l in lines:
        if l.startswith("#"):
            comments.append(l[1:].strip())
        else:
            body.append(l)
    reader = csv.DictReader(body)
    rows = list(reader)
    return comments, reader.fieldnames or [], rows


def label(r):
    text = r["class"]
    if r["class"] == "periodic":
        text += " %s/%s" % (r["period"], r["cycles"])
        if r.get("sticks") == "true":
            text += " sticks"
    return text


def subtitle(comments):
    for c in comments:
        if c.startswith("non_default:"):
            return c[len("non_default:"):].strip()
    return ""


def census_map(comments, fields, rows, out, title):
    keys = fields[1:fields.index("attractor")]
    ids = [int(r["attractor"]) for r in rows]
    names = {}
    for r in rows:
        names.setdefault(int(r["attractor"]), label(r))
    count = {i: ids.count(i) for i in names}
    n = max(names) + 1
    cmap = ListedColormap([PALETTE[i % len(PALETTE)] for i in range(n)])
    fig, ax = plt.subplots(figsize=(7, 5))
    x = [float(r[keys[0]]) for r in rows]
    if len(keys) >= 2:
        y = [float(r[keys[1]]) for r in rows]
        ax.scatter(x, y, c=ids, cmap=cmap, vmin=-0.5, vmax=n - 0.5, s=max(4, 9000 / max(len(rows), 1)), marker="s",
                   linewidths=0)
        ax.set_ylabel(keys[1])
    else:
        ax.scatter(x, [0] * len(x), c=ids, cmap=cmap, vmin=-0.5, vmax=n - 0.5, s=40, marker="s")
        ax.set_yticks([])
    ax.set_xlabel(keys[0])
    handles = [plt.Line2D([], [], marker="s", linestyle="", color=PALETTE[i % len(PALETTE)],
                          label="%d: %s (%.1f %%)" % (i, names[i], 100.0 * count[i] / len(rows)))
               for i in sorted(names)]
    ax.legend(handles=handles, loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8, frameon=False)
    ax.set_title(title or "attractor of each release state", fontsize=10)
    sub = subtitle(comments)
    if sub:
        fig.text(0.01, 0.01, sub, fontsize=6, color="0.4")
    fig.savefig(out, dpi=150, bbox_inches="tight")


def fraction_diagram(comments, rows, out, title):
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
            names[b] = label(r)
    for b in branches:  # a sticking orbit's P (its chatter count) may change along the branch
        if len(periods[b]) > 1:
            r = next(x for x in rows if int(x["branch"]) == b)
            names[b] = "periodic %d-%d/%s%s" % (min(periods[b]), max(periods[b]), r["cycles"],
                                                " sticks" if r.get("sticks") == "true" else "")
    share = {b: [0.0] * len(values) for b in branches}
    for r in rows:
        share[int(r["branch"])][values.index(r["value"])] = float(r["fraction"])
    x = [float(v) for v in values]
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.stackplot(x, [share[b] for b in branches], colors=[PALETTE[b % len(PALETTE)] for b in branches],
                 labels=["%d: %s" % (b, names[b]) for b in branches], step=None)
    vary = next((c for c in comments if c.startswith("vary=")), "vary=value")
    ax.set_xlabel(vary.split()[0][len("vary="):])
    ax.set_ylabel("share of release states")
    ax.set_ylim(0, 1)
    ax.set_xlim(min(x), max(x))
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8, frameon=False)
    ax.set_title(title or "basin fractions, attractors followed over the parameter", fontsize=10)
    sub = subtitle(comments)
    if sub:
        fig.text(0.01, 0.01, sub, fontsize=6, color="0.4")
    fig.savefig(out, dpi=150, bbox_inches="tight")


def sweep_fraction_map(comments, fields, rows, out, title):
    """A sweep CSV with [basins] columns: periodic_fraction over its two axes."""
    import math
    keys = fields[1:fields.index("class")]
    if len(keys) != 2:
        print("tools/plot basins: a [basins] sweep map needs two axes (this one has %d)" % len(keys), file=sys.stderr)
        sys.exit(2)
    xs = sorted({float(r[keys[0]]) for r in rows})
    ys = sorted({float(r[keys[1]]) for r in rows})
    grid = [[float("nan")] * len(xs) for _ in ys]
    for r in rows:
        if r["class"] == "failed" or r["periodic_fraction"] == "":
            continue
        grid[ys.index(float(r[keys[1]]))][xs.index(float(r[keys[0]]))] = float(r["periodic_fraction"])
    logx = xs[0] > 0 and xs[-1] / xs[0] > 100
    fig, ax = plt.subplots(figsize=(7, 4.5))

    def edges(v, log):
        if len(v) == 1:
            return [v[0] * 0.9, v[0] * 1.1] if log else [v[0] - 0.5, v[0] + 0.5]
        t = [math.log10(x) for x in v] if log else list(v)
        mid = [(a + b) / 2 for a, b in zip(t, t[1:])]
        e = [2 * t[0] - mid[0]] + mid + [2 * t[-1] - mid[-1]]
        return [10 ** x for x in e] if log else e

    mesh = ax.pcolormesh(edges(xs, logx), edges(ys, False), grid, cmap="viridis", vmin=0, vmax=1, shading="flat")
    if logx:
        ax.set_xscale("log")
    ax.set_xlabel(keys[0])
    ax.set_ylabel(keys[1])
    fig.colorbar(mesh, ax=ax, label="share of release states reaching a periodic motion")
    ax.set_title(title or "periodic share over release states", fontsize=10)
    basins = next((c for c in comments if c.startswith("basins:")), "")
    if basins:
        fig.text(0.01, 0.01, basins, fontsize=6, color="0.4")
    fig.savefig(out, dpi=150, bbox_inches="tight")


def main():
    p = argparse.ArgumentParser(prog="tools/plot basins", description=__doc__.split("\n\n")[0])
    p.add_argument("csv")
    p.add_argument("--out", required=True)
    p.add_argument("--title", default="")
    a = p.parse_args()
    try:
        comments, fields, rows = read(a.csv)
    except OSError as e:
        print("tools/plot basins: %s: %s" % (a.csv, e.strerror), file=sys.stderr)
        sys.exit(2)
    if not rows:
        print("tools/plot basins: %s: no rows" % a.csv, file=sys.stderr)
        sys.exit(2)
    if fields and fields[0] == "value" and "branch" in fields:
        fraction_diagram(comments, rows, a.out, a.title)
    elif fields and fields[0] == "index" and "periodic_fraction" in fields:
        sweep_fraction_map(comments, fields, rows, a.out, a.title)
    elif fields and fields[0] == "index" and "attractor" in fields:
        census_map(comments, fields, rows, a.out, a.title)
    else:
        print("tools/plot basins: %s: not a gallop basins CSV (header %s)" % (a.csv, ",".join(fields[:3])), file=sys.stderr)
        sys.exit(2)


if __name__ == "__main__":
    main()
