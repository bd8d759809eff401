#!/usr/bin/env python3
"""2-D map of a gallop sweep CSV: motion class (left) and period P/K (right).

    tools/plot map CSV --out PNG [options]

The CSV is any `gallop sweep` (or merged shards) output with two axes, or one
list-valued axis of two components (e.g. feet.positions = [x0, x1]), which
is drawn as two axes. A one-axis sweep is drawn as two strips over its axis (class,
P/K; string values such as floor.material as categories). A sweep of three or more
axes is drawn at one grid value of each extra axis: --slice KEY=VALUE (repeatable;
the nearest grid value is taken and named on stderr); without it, it is refused.
The first axis goes on x, the second on y (--swap exchanges them); axes are linear
unless --log-x / --log-y (or --logx auto: log when the values are log-spaced).
Lengths in metres are drawn in mm. Points a shard did not compute stay blank.
The title is the study's description and file name (the CSV's `# study=` note),
never a path; --describe prints title, labels and legends as JSON.

Left panel: the class column in categorical colours (legend: fraction of points).
Right panel: periodic points coloured by their period, P impacts over K drive
periods (the most common P/K get their own colour, the rest "other periodic");
non-periodic points light grey, out_of_model points in their class colour.

out_of_model (heave + pitch maps): the body's pitch passed the small-angle bound
(0.1 rad unless the study's [run] small_angle_limit says otherwise) somewhere in the
run, so the small-angle equations say nothing about a crawler there; it has its own
colour and legend entry in both panels.

Shared palettes (tools/gallop_tools/figure.py): the classes in one set of colours in every
figure, P/K values in another that shares no hue with it (blues, yellows, slates).
Axis labels come from the CSV's key names, with the units `gallop params --json`
gives (build/gallop or $GALLOP; a built-in table when no binary runs), in mathtext.

Foot-position axes (feet.positions[i]) get dashed lines at the nodes of the drive
mode, from `gallop modes --json` with the CSV's `# fixed:` keys (the analytic mode-1
nodes, 0.2242 L and 0.7758 L, when no binary runs; --nodes no: none).
A drive.voltage axis gets a Gamma_0 scale (the gamma_0 column) on the opposite side;
when Gamma_0 per volt changes along the other axis (stator.length), the scale is that
of the first --mark's line (else the middle one) and lines of constant Gamma_0 are
drawn. Points past the small-angle bound (class out_of_model, or max_pitch_run_rad
above the run's small_angle_limit) are hatched in both panels.

--table-windows draws the table-limit (bouncing-ball) closed forms of
model.md s.4 over a table.gamma x contact.restitution map:
    Gamma_n(e)    = n pi (1-e)/(1+e)                          (solid; period-1 orbit
                                                               with n drive periods
                                                               between impacts appears)
    Gamma_n,PD(e) = sqrt(Gamma_n^2 + (2(1+e^2)/(1+e)^2)^2)    (dashed; it period-doubles)
for n = 1..4 (--windows N for more).

--curves FILE.csv (repeatable) draws the curves of `gallop continue --vary2 KEY2=FROM:TO
--follow fold|flip` (the exact edges of a periodic window, e.g. where the period-1 orbit
folds into being and where it flips) over a map whose two axes are KEY and KEY2.

Overlay hook: --overlay FILE.py loads FILE.py and calls its
`overlay(ax, info)` for each panel, with info = {"panel": "class"|"period",
"xkey", "ykey", "xscale", "yscale" (factor applied to the axis values, e.g. 1e3
for mm), "rows": the CSV rows (dicts of strings), "meta": the first-line fields}.
--mark X,Y[,LABEL] (repeatable) marks a point, in the CSV's units (SI).
"""
import argparse
import math
import os
from types import SimpleNamespace

import numpy as np
from matplotlib.colors import ListedColormap, BoundaryNorm
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from . import figure as fg
from . import readers as rd
from .figure import CLASS_COLOURS, CLASS_ORDER, NOT_PERIODIC, OTHER_PERIODIC, PERIOD_COLOURS, cell_edges, plt
from .gallop import run_json

PROG = "tools/plot map"
CLASS_LABELS = {"out_of_model": "out_of_model (pitch past the small-angle bound)"}
OUT_OF_MODEL = "out_of_model"
HATCH_COLOUR = "#9A9A9A"  # the small-angle shading: visible on black and on white


def pct(f):
    return f"{100 * f:.1f}%" if f == 0 or f >= 0.001 else f"{100 * f:.2g}%"


display_scale = fg.display_scale


def axis_columns(axes, rows, path):
    """[(label_key, component or None, values per row)] for the drawn axes: two for a
    map, one (numbers, or strings drawn as categories) for a one-axis sweep."""
    if len(axes) == 2:
        out = []
        for key in axes:
            try:
                vals = [float(r[key]) for r in rows]
            except ValueError:
                rd.fail(PROG, f"{path}: axis {key} is not numeric (a map needs two numeric axes)")
            out.append((key, None, vals))
        return out
    if len(axes) == 1:
        key = axes[0]
        parts = [r[key].split(",") for r in rows]
        if rows and all(len(p) == 2 for p in parts):
            try:
                return [(key, i, [float(p[i]) for p in parts]) for i in (0, 1)]
            except ValueError:
                pass
        try:
            return [(key, None, [float(r[key]) for r in rows])]
        except ValueError:
            return [(key, None, [r[key] for r in rows])]  # categories (floor.material, lists)
    rd.fail(PROG, f"{path}: {len(axes)} axes ({','.join(axes)}): a map draws one or two")


def cell_centres_grid(rows, xv, yv, xi, yi, column, shape):
    """A column's numbers on the map grid (NaN where missing or not a number)."""
    g = np.full(shape, np.nan)
    for r, x, y in zip(rows, xv, yv):
        try:
            g[yi[y], xi[x]] = rd.to_float(r.get(column, ""))
        except ValueError:
            pass
    return g


def parse_fixed(meta):
    """The `# fixed: K=V ...` provenance line as [(key, value)] (empty if absent)."""
    out = []
    for word in (meta.get("fixed") or meta.get("non_default") or "").split():
        if "=" in word:
            k, v = word.split("=", 1)
            out.append((k, v))
    return out


# Nodes of the first bending mode of a uniform free-free Euler-Bernoulli beam, as a
# fraction of its length (cos(bL) cosh(bL) = 1, bL = 4.7300); used when no gallop
# binary can say where the drive mode's nodes are.
EB_MODE1_NODE_FRACTIONS = (0.2241575, 0.7758425)


def mode_nodes(meta):
    """(nodes in m, description) of the mode the crawler is driven at: from `gallop modes
    --json` with the CSV's fixed keys, else the analytic mode 1 of the uniform beam."""
    fixed = parse_fixed(meta)
    args = ["modes"]
    for k, v in fixed:
        if not k.startswith("feet."):  # the feet are massless: the modes do not depend on them
            args += ["--set", f"{k}={v}"]
    j = run_json(args)
    if isinstance(j, dict) and j.get("modes"):
        f = j.get("drive_frequency_hz")
        modes = [m for m in j["modes"] if m.get("nodes_m")]
        if modes:
            m = min(modes, key=lambda m: abs(m["frequency_hz"] - f)) if f else modes[0]
            return list(m["nodes_m"]), f"nodes of mode {m.get('n', '?')} ({m['frequency_hz'] / 1e3:.1f} kHz)"
    length = dict(fixed).get("stator.length")
    try:
        length = float(length) if length is not None else 0.028
    except ValueError:
        length = 0.028
    return [length * f for f in EB_MODE1_NODE_FRACTIONS], "nodes of bending mode 1 (uniform beam)"


def gamma_lines(rows, key, vals, other):
    """For a drive.voltage axis: {other-axis value: gamma_0 / voltage}, when that ratio is
    one constant along each line of the other axis (None otherwise)."""
    if key != "drive.voltage":
        return None
    r = {}
    for row, v, o in zip(rows, vals, other):
        g = rd.to_float(row.get("gamma_0", ""))
        if math.isnan(g) or v <= 0:
            return None
        r.setdefault(o, []).append(g / v)
    out = {}
    for o, lst in r.items():
        if max(lst) - min(lst) > 1e-6 * max(lst):
            return None
        out[o] = lst[0]
    return out or None


def categorical_strips(a, meta, key, vals, rows, taken=()):
    """A one-axis sweep: the class and the P/K of every value, as two strips over the axis."""
    numeric = all(isinstance(v, float) for v in vals)
    n = len(rows)
    if numeric:
        fac, unit = display_scale(key)
        uniq = sorted(set(vals))
        log = fg.log_axis(a.logx, uniq)
        if log and uniq[0] <= 0:
            rd.fail(PROG, f"{a.csv}: a log axis needs positive values")
        edges = cell_edges(uniq, log) * fac
        pos = {v: i for i, v in enumerate(uniq)}
    else:
        fac, unit, log = 1.0, "", False
        uniq = list(dict.fromkeys(vals))
        edges = np.arange(len(uniq) + 1) - 0.5
        pos = {v: i for i, v in enumerate(uniq)}
    pk = {}
    for r in rows:
        if r["class"] == "periodic":
            k = period_key(r, a.period_by)
            pk[k] = pk.get(k, 0) + 1
    top = sorted(k for k, _ in sorted(pk.items(), key=lambda kv: (-kv[1], kv[0]))[:max(0, a.periods)])
    pcol = {k: PERIOD_COLOURS[i % len(PERIOD_COLOURS)] for i, k in enumerate(top)}
    fig, (ax1, ax2) = plt.subplots(2, 1, figsize=(11, 4.4), sharex=True)
    for r, v in zip(rows, vals):
        i = pos[v]
        c = r["class"]
        ax1.axvspan(edges[i], edges[i + 1], color=CLASS_COLOURS.get(rd.shown_class(r), fg.UNKNOWN_CLASS_COLOUR), lw=0)
        if c == "periodic":
            col = pcol.get(period_key(r, a.period_by), OTHER_PERIODIC)
        else:
            col = CLASS_COLOURS[OUT_OF_MODEL] if c == OUT_OF_MODEL else NOT_PERIODIC
        ax2.axvspan(edges[i], edges[i + 1], color=col, lw=0)
    for ax, what in ((ax1, "motion class"), (ax2, "P/K" if a.period_by == "pk" else "P")):
        ax.set_yticks([])
        ax.set_ylabel(what, rotation=0, ha="right", va="center")
        ax.set_xlim(edges[0], edges[-1])
        if log:
            ax.set_xscale("log")
    if not numeric:
        ax2.set_xticks(range(len(uniq)))
        ax2.set_xticklabels(uniq, rotation=30 if max(len(u) for u in uniq) > 8 else 0)
    ax2.set_xlabel(a.xlabel or fg.label(key, unit=unit))
    fr = rd.class_fractions(rows, shown=True)
    present = [c for c in CLASS_ORDER if c in fr] + sorted(set(fr) - set(CLASS_ORDER))
    h1 = [Patch(color=CLASS_COLOURS.get(c, fg.UNKNOWN_CLASS_COLOUR), label=f"{c} {pct(fr[c])}") for c in present]
    h2 = [Patch(color=pcol[k], label=(f"P/K={k[0]}/{k[1]} " if a.period_by == "pk" else f"P={k[0]} ") + pct(pk[k] / n))
          for k in top]
    other = sum(pk.values()) - sum(pk[k] for k in top)
    if other:
        h2.append(Patch(color=OTHER_PERIODIC, label=f"other periodic {pct(other / n)}"))
    h2.append(Patch(color=NOT_PERIODIC, label="not periodic"))
    ax1.legend(handles=h1, loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False,
               ncol=1 if len(h1) <= 4 else 2)
    ax2.legend(handles=h2, loc="center left", bbox_to_anchor=(1.01, 0.5), fontsize=8, frameon=False,
               ncol=1 if len(h2) <= 4 else 2)
    sub = "" if a.title else fg.provenance_subtitle(meta)
    at = f" at {fg.slice_text(taken)}" if taken else ""
    fig.suptitle((a.title or fg.study_title(meta, a.csv, a.axes, f"{n} points, one axis{at}")) +
                 (f"\n{sub}" if sub else ""), fontsize=11)
    fig.tight_layout()
    fg.finish(fig, a, PROG)
    return 0


def table_windows(ax, xkey, ykey, nmax, e_range, g_range):
    keys = {xkey, ykey}
    if keys != {"table.gamma", "contact.restitution"}:
        rd.fail(PROG, "--table-windows needs the axes table.gamma and contact.restitution")
    e = np.linspace(max(0.0, e_range[0]), min(0.999, e_range[1]), 400)
    handles = []
    for n in range(1, nmax + 1):
        g_n = n * math.pi * (1 - e) / (1 + e)
        g_pd = np.sqrt(g_n ** 2 + (2 * (1 + e ** 2) / (1 + e) ** 2) ** 2)
        for g, style in ((g_n, "-"), (g_pd, "--")):
            ok = (g >= g_range[0]) & (g <= g_range[1])
            gx, ey = np.where(ok, g, np.nan), e
            if xkey == "table.gamma":
                ax.plot(gx, ey, style, color="k", lw=1.6)
                ax.plot(gx, ey, style, color="w", lw=0.6)
            else:
                ax.plot(ey, gx, style, color="k", lw=1.6)
                ax.plot(ey, gx, style, color="w", lw=0.6)
        # label each curve pair with its n at the low-e end of Gamma_n
        i = np.argmin(np.abs(e - (e_range[0] + 0.08 * (e_range[1] - e_range[0]))))
        if g_range[0] <= g_n[i] <= g_range[1]:
            xy = (g_n[i], e[i]) if xkey == "table.gamma" else (e[i], g_n[i])
            ax.annotate(f"n={n}", xy, xytext=(3, 3), textcoords="offset points", fontsize=8,
                        color="k", bbox=dict(boxstyle="round,pad=0.1", fc="w", ec="none", alpha=0.7))
    handles.append(Line2D([], [], color="k", ls="-", label=r"$\Gamma_n=n\pi(1-e)/(1+e)$"))
    handles.append(Line2D([], [], color="k", ls="--", label=r"$\Gamma_{n,PD}$ (period doubling)"))
    return handles


def period_key(row, by):
    return (int(row["period"]), int(row["cycles"])) if by == "pk" else (int(row["period"]), 0)


def load_overlay(path):
    import importlib.util
    spec = importlib.util.spec_from_file_location("gallop_plot_overlay", path)
    if spec is None or spec.loader is None:
        rd.fail(PROG, f"{path}: cannot load the overlay module")
    mod = importlib.util.module_from_spec(spec)
    try:
        spec.loader.exec_module(mod)
    except Exception as e:  # noqa: BLE001 - any error of user code is one line
        rd.fail(PROG, f"{path}: overlay module failed to load ({e})")
    if not hasattr(mod, "overlay"):
        rd.fail(PROG, f"{path}: overlay module has no function overlay(ax, info)")
    return mod.overlay


def small_angle_limit(meta):
    """The run's out_of_model bound (the `# run:` line's small_angle_limit, else 0.1 rad)."""
    for src in (meta.get("run", ""), " ".join(f"{k}={v}" for k, v in meta.items())):
        for word in src.replace(",", " ").split():
            if word.startswith("small_angle_limit="):
                try:
                    return float(word.split("=", 1)[1])
                except ValueError:
                    pass
    return 0.1


def map_grid(a, cols, rows):
    """The two drawn axes: per axis (x, y) its key and list element, the values per row,
    the sorted distinct values and their index, the display factor and unit, log or not,
    the cell edges and centres (display units); and the class grid with its classes."""
    (xkey, xcomp, xv), (ykey, ycomp, yv) = cols

    g = SimpleNamespace(xv=xv, yv=yv)
    g.xkey, g.xcomp = fg.split_element(xkey, xcomp)
    g.ykey, g.ycomp = fg.split_element(ykey, ycomp)
    g.xfac, g.xunit = display_scale(g.xkey)
    g.yfac, g.yunit = display_scale(g.ykey)
    g.xs, g.ys = sorted(set(xv)), sorted(set(yv))
    g.xlog, g.ylog = fg.log_axis(a.logx, g.xs), fg.log_axis(a.logy, g.ys)
    if (g.xlog and g.xs[0] <= 0) or (g.ylog and g.ys[0] <= 0):
        rd.fail(PROG, f"{a.csv}: a log axis needs positive values")
    g.xi = {v: i for i, v in enumerate(g.xs)}
    g.yi = {v: i for i, v in enumerate(g.ys)}
    g.xe, g.ye = cell_edges(g.xs, g.xlog) * g.xfac, cell_edges(g.ys, g.ylog) * g.yfac
    g.xc, g.yc = np.asarray(g.xs) * g.xfac, np.asarray(g.ys) * g.yfac
    g.shape = (len(g.ys), len(g.xs))
    return g


def draw_panels(a, g, rows):
    """The class panel and the P/K panel, with their scales and axis labels:
    (fig, (ax1, ax2), the classes present, the top P/K, the count of each P/K)."""
    classes = [rd.shown_class(r) for r in rows]
    present = [c for c in CLASS_ORDER if c in classes] + sorted(set(classes) - set(CLASS_ORDER))
    cidx = {c: i for i, c in enumerate(present)}
    cgrid = np.full(g.shape, np.nan)
    pgrid = np.full(g.shape, np.nan)
    pk = {}
    for r in rows:
        if r["class"] == "periodic":
            key = period_key(r, a.period_by)
            pk[key] = pk.get(key, 0) + 1
    top = [k for k, _ in sorted(pk.items(), key=lambda kv: (-kv[1], kv[0]))[:max(0, a.periods)]]
    top.sort()
    # 0: not periodic, 1: other periodic, 2: out_of_model (the period of its equations
    # says nothing about a crawler), then the top P/K
    pidx = {k: i + 3 for i, k in enumerate(top)}
    for r, x, y in zip(rows, g.xv, g.yv):
        j, i = g.xi[x], g.yi[y]
        cgrid[i, j] = cidx[rd.shown_class(r)]
        if r["class"] == "periodic":
            pgrid[i, j] = pidx.get(period_key(r, a.period_by), 1)
        else:
            pgrid[i, j] = 2 if r["class"] == OUT_OF_MODEL else 0
    g.out_of_model = cgrid == cidx.get(OUT_OF_MODEL, -1)

    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(14, 6.2), sharex=True, sharey=True)
    cmap1 = ListedColormap([fg.class_colour(c) for c in present])
    ax1.pcolormesh(g.xe, g.ye, np.ma.masked_invalid(cgrid), cmap=cmap1,
                   norm=BoundaryNorm(np.arange(len(present) + 1) - 0.5, len(present)), shading="flat")
    pcols = [NOT_PERIODIC, OTHER_PERIODIC, CLASS_COLOURS[OUT_OF_MODEL]] + \
        [PERIOD_COLOURS[i % len(PERIOD_COLOURS)] for i in range(len(top))]
    ax2.pcolormesh(g.xe, g.ye, np.ma.masked_invalid(pgrid), cmap=ListedColormap(pcols),
                   norm=BoundaryNorm(np.arange(len(pcols) + 1) - 0.5, len(pcols)), shading="flat")

    def axis_label(key, comp, unit, override):
        return override or fg.label(key, unit=unit, component=comp)

    for ax in (ax1, ax2):
        if g.xlog:
            ax.set_xscale("log")
        if g.ylog:
            ax.set_yscale("log")
        ax.set_xlim(g.xe[0], g.xe[-1])
        ax.set_ylim(g.ye[0], g.ye[-1])
        ax.set_xlabel(axis_label(g.xkey, g.xcomp, g.xunit, a.xlabel))
    ax1.set_ylabel(axis_label(g.ykey, g.ycomp, g.yunit, a.ylabel))
    return fig, (ax1, ax2), present, top, pk


def hatch_small_angle(g, axs, rows, meta, extra):
    """The small-angle model exceeded (heave + pitch maps): out_of_model, or a whole-run
    pitch past the bound, hatched over both panels."""
    limit = small_angle_limit(meta)
    pitch = cell_centres_grid(rows, g.xv, g.yv, g.xi, g.yi, "max_pitch_run_rad", g.shape)
    exceeded = (np.nan_to_num(pitch, nan=0.0) > limit) | g.out_of_model
    if not exceeded.any():
        return
    for ax in axs:
        hz = ax.pcolor(g.xe, g.ye, np.ma.masked_where(~exceeded, np.ones(g.shape)), facecolor="none",
                       edgecolor=HATCH_COLOUR, hatch="////", linewidth=0, zorder=2)
        hz.set_facecolor("none")
    extra.append(Patch(facecolor="w", edgecolor=HATCH_COLOUR, hatch="////",
                       label=f"small-angle model exceeded ($|\\theta| > {limit:g}$ rad)"))


def draw_nodes(g, axs, meta, extra):
    """Foot-position axes: lines at the nodes of the drive mode (a foot between them moves
    in antiphase with one outside them)."""
    nodes, what = mode_nodes(meta)
    for ax in axs:
        for node in nodes:
            if g.xkey == "feet.positions" and g.xe[0] <= node * g.xfac <= g.xe[-1]:
                ax.axvline(node * g.xfac, color="w", lw=2.2, zorder=3)
                ax.axvline(node * g.xfac, color="k", lw=1.0, ls="--", zorder=3)
            if g.ykey == "feet.positions" and g.ye[0] <= node * g.yfac <= g.ye[-1]:
                ax.axhline(node * g.yfac, color="w", lw=2.2, zorder=3)
                ax.axhline(node * g.yfac, color="k", lw=1.0, ls="--", zorder=3)
    shown = [f"{v * 1e3:.3f}" for v in nodes]
    extra.append(Line2D([], [], color="k", ls="--", label=f"{what}: {', '.join(shown)} mm"))


def gamma_scales(a, g, axs, rows, extra):
    """A drive.voltage axis gets a second scale, foot 0's Gamma (the gamma_0 column): its
    own when Gamma / V is one constant over the map, else that of a reference line of the
    other axis (the first --mark's, or the middle one), with iso-Gamma contours drawn."""
    gamma_text = r"foot 0: $\Gamma_0 = A_0\omega^2/g$ (gamma_0)"
    for key, vals, other, fac, which in ((g.xkey, g.xv, g.yv, g.xfac, "x"), (g.ykey, g.yv, g.xv, g.yfac, "y")):
        lines = gamma_lines(rows, key, vals, other)
        if lines is None:
            continue
        ratios = list(lines.values())
        label = gamma_text
        if max(ratios) - min(ratios) > 1e-6 * max(ratios):
            want = None
            if a.mark:
                try:
                    mparts = a.mark[0].split(",")
                    want = float(mparts[1] if which == "x" else mparts[0])
                except (ValueError, IndexError):
                    want = None
            okeys = sorted(lines)
            ref = min(okeys, key=lambda o: abs(o - want)) if want is not None else okeys[len(okeys) // 2]
            ratio = lines[ref]
            okey = g.ykey if which == "x" else g.xkey
            oscale, ounit = display_scale(okey)
            label = r"foot 0: $\Gamma_0$ at " + f"{okey} = {ref * oscale:g} {ounit}".rstrip()
            ggrid = cell_centres_grid(rows, g.xv, g.yv, g.xi, g.yi, "gamma_0", g.shape)
            levels = [v for v in (1, 1.5, 3, 10, 100, 1000, 1e4) if np.nanmin(ggrid) < v < np.nanmax(ggrid)]
            if levels:
                for ax in axs:
                    ax.contour(g.xc, g.yc, ggrid, levels=levels, colors="w", linewidths=2.0, zorder=3)
                    cs = ax.contour(g.xc, g.yc, ggrid, levels=levels, colors="k", linewidths=0.8, zorder=3)
                    for t in ax.clabel(cs, fmt=lambda v: f"$\\Gamma_0$={v:g}", fontsize=7.5, inline=True):
                        t.set_bbox(dict(boxstyle="round,pad=0.1", fc="w", ec="none", alpha=0.8))
                extra.append(Line2D([], [], color="k", lw=0.8, label=r"foot 0: $\Gamma_0$ = const."))
        else:
            ratio = ratios[0]
        k = ratio / fac
        fwd, inv = (lambda v, k=k: v * k), (lambda gamma, k=k: gamma / k)
        for ax in axs:
            sec = ax.secondary_xaxis("top", functions=(fwd, inv)) if which == "x" else \
                ax.secondary_yaxis("right", functions=(fwd, inv))
            (sec.set_xlabel if which == "x" else sec.set_ylabel)(label, fontsize=9)


def legend_handles(a, rows, present, top, pk):
    """The class panel's legend (each class with its share) and the P/K panel's."""
    n = len(rows)
    fr = rd.class_fractions(rows, shown=True)
    h1 = [Patch(color=fg.class_colour(c), label=f"{CLASS_LABELS.get(c, c)} {pct(fr.get(c, 0))}") for c in present]
    h2 = [Patch(color=PERIOD_COLOURS[i % len(PERIOD_COLOURS)],
                label=(f"P/K={k[0]}/{k[1]} " if a.period_by == "pk" else f"P={k[0]} ") + pct(pk[k] / n))
          for i, k in enumerate(top)]
    other = sum(pk.values()) - sum(pk[k] for k in top)
    if other:
        h2.append(Patch(color=OTHER_PERIODIC, label=f"other periodic {pct(other / n)}"))
    if OUT_OF_MODEL in fr:
        h2.append(Patch(color=CLASS_COLOURS[OUT_OF_MODEL], label=f"out of model {pct(fr[OUT_OF_MODEL])}"))
    h2.append(Patch(color=NOT_PERIODIC, label="not periodic"))
    return h1, h2


def draw_table_windows(a, g, axs):
    """--table-windows over both panels; its legend entries."""
    lo_e = min(g.ys if g.ykey == "contact.restitution" else g.xs)
    hi_e = max(g.ys if g.ykey == "contact.restitution" else g.xs)
    gvals = g.xs if g.xkey == "table.gamma" else g.ys
    gfac = g.xfac if g.xkey == "table.gamma" else g.yfac
    g_range = (cell_edges(gvals, g.xlog if g.xkey == "table.gamma" else g.ylog)[[0, -1]] * gfac)
    for ax in axs:
        windows = table_windows(ax, g.xkey, g.ykey, a.windows, (lo_e, hi_e), g_range)
    return windows


CURVE_STYLES = {"fold": ("-", "#D81B60"), "flip": ("--", "#1E88E5")}


def draw_curve(g, axs, path):
    """One --curves file over both panels; its legend entry."""
    try:
        cmeta, crows = rd.read_curve(path)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    k1, k2 = cmeta.get("vary"), cmeta.get("vary2")
    if {k1, k2} != {g.xkey, g.ykey}:
        rd.fail(PROG, f"--curves {path}: its keys {k1}, {k2} are not the map's axes {g.xkey}, {g.ykey}")
    v1 = [rd.to_float(r["value"]) for r in crows]
    v2 = [rd.to_float(r["value2"]) for r in crows]
    cx, cy = (v1, v2) if k1 == g.xkey else (v2, v1)
    follow = cmeta.get("follow", "curve")
    ls, colour = CURVE_STYLES.get(follow, ("-", "k"))
    for ax in axs:
        ax.plot([v * g.xfac for v in cx], [v * g.yfac for v in cy], ls, color="w", lw=2.6, zorder=6)
        ax.plot([v * g.xfac for v in cx], [v * g.yfac for v in cy], ls, color=colour, lw=1.4, zorder=7)
    return Line2D([], [], color=colour, ls=ls, lw=1.4, label=f"{follow} curve ({os.path.basename(path)})")


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="sweep CSV (gallop sweep / gallop merge output)")
    fg.add_figure_args(p, mark=True, swap=True)
    fg.add_log_arg(p, "x")
    fg.add_log_arg(p, "y")
    p.add_argument("--xlabel", default=None)
    p.add_argument("--ylabel", default=None)
    p.add_argument("--period-by", choices=["pk", "p"], default="pk",
                   help="right panel colours: by P/K (default) or by P alone (for long flights, where K varies)")
    p.add_argument("--periods", type=int, default=9, help="distinct P/K colours before 'other periodic' (default 9)")
    p.add_argument("--table-windows", action="store_true",
                   help="draw Gamma_n(e) and Gamma_n,PD(e) (model.md s.4) over a table.gamma x contact.restitution map")
    p.add_argument("--windows", type=int, default=4, help="n = 1..N for --table-windows (default 4)")
    p.add_argument("--nodes", choices=["auto", "no"], default="auto",
                   help="foot-position axes: lines at the drive mode's nodes (gallop modes --json; default auto)")
    p.add_argument("--curves", action="append", default=[], metavar="FILE.csv",
                   help="a gallop continue --vary2 curve CSV to draw over both panels (repeatable)")
    p.add_argument("--overlay", default=None, metavar="FILE.py",
                   help="module with overlay(ax, info), called for each panel")
    fg.add_slice_arg(p)
    a = p.parse_args(argv)
    fg.check_out(PROG, a)

    try:
        meta, axes, rows = rd.read_sweep(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    if not rows:
        rd.fail(PROG, f"{a.csv}: no data rows")
    a.axes = axes  # the CSV's, for the study's description
    axes, rows, taken = fg.apply_slices(PROG, a.csv, axes, rows, a.slice, 2)
    cols = axis_columns(axes, rows, a.csv)
    if len(cols) == 1:
        return categorical_strips(a, meta, cols[0][0], cols[0][2], rows, taken)
    if a.swap:
        cols = cols[::-1]
    g = map_grid(a, cols, rows)
    fig, axs, present, top, pk = draw_panels(a, g, rows)
    extra = []
    hatch_small_angle(g, axs, rows, meta, extra)
    if a.nodes == "auto" and "feet.positions" in (g.xkey, g.ykey):
        draw_nodes(g, axs, meta, extra)
    gamma_scales(a, g, axs, rows, extra)
    pad = 14 if a.mark else 6  # room for a mark on the top edge
    axs[0].set_title("motion class", pad=pad)
    axs[1].set_title(pad=pad, label="period of the periodic points: $P$ impacts / $K$ drive periods"
                     if a.period_by == "pk" else "period of the periodic points: $P$ impacts in the pattern (any $K$)")
    h1, h2 = legend_handles(a, rows, present, top, pk)
    if a.table_windows:
        extra += draw_table_windows(a, g, axs)
    for path in a.curves:
        extra.append(draw_curve(g, axs, path))
    for m in a.mark:
        mx, my, mark_label = fg.parse_mark(PROG, m)
        if a.swap and len(axes) == 1:  # a list key's two elements: the mark's too
            mx, my = my, mx
        fx = fy = 0.0
        if mark_label is not None:  # where the label goes
            fx = fg.axis_fraction(mx * g.xfac, g.xe[0], g.xe[-1], g.xlog)
            fy = fg.axis_fraction(my * g.yfac, g.ye[0], g.ye[-1], g.ylog)
        for ax in axs:
            fg.draw_mark(ax, mx * g.xfac, my * g.yfac, mark_label, fx, fy)
    if a.overlay:
        hook = load_overlay(a.overlay)
        for ax, panel in zip(axs, ("class", "period")):
            hook(ax, {"panel": panel, "xkey": g.xkey, "ykey": g.ykey, "xscale": g.xfac, "yscale": g.yfac,
                      "rows": rows, "meta": meta})
    axs[0].legend(handles=h1 + extra, loc="upper center", bbox_to_anchor=(0.5, -0.13),
                  ncol=3 if len(extra) < 2 else 2, fontsize=8.5, frameon=False)
    axs[1].legend(handles=h2, loc="upper center", bbox_to_anchor=(0.5, -0.13), ncol=3, fontsize=8.5, frameon=False)
    shard = meta.get("shard", "1/1")
    what = f"{len(rows)} points" + ("" if shard == "1/1" else f" (shard {shard})") + \
        (f" at {fg.slice_text(taken)}" if taken else "")
    title = a.title or fg.study_title(meta, a.csv, a.axes, what)
    sub = "" if a.title else fg.provenance_subtitle(meta)
    fig.suptitle(title + (f"\n{sub}" if sub else ""), fontsize=None if not sub else 11)
    fig.tight_layout()
    fg.finish(fig, a, PROG)
    return 0
