"""Plot the forward speed of a gallop sweep CSV (CSV format 5: friction).

  tools/plot speed SWEEP.csv --out speed.png [--title T] [--swap] [--slice KEY=VALUE]...

Two axes: the mean forward speed (speed_m_s, along the stator's +x) as a diverging
colour map over the grid, each cell marked where the vertical motion is periodic (a
dot: the gait repeats with it; a ring: the vertical motion repeats but the surge
drifts), and beside it the motion class of every cell in the class palette of
`tools/plot map` (each class its own colour). One axis: the speed with its standard
error against the axis, each point in its class's colour. Points where friction is not
modelled (empty speed) stay blank. A sweep of more axes is drawn at one grid value of
each extra axis (--slice KEY=VALUE, the nearest value taken and named on stderr);
without it, it is refused. Axes are linear unless --log-x / --log-y; lengths in mm;
units from `gallop params` and `gallop columns`; legends outside the data.
"""
import argparse
import math

import numpy as np
from matplotlib.colors import BoundaryNorm, ListedColormap, TwoSlopeNorm
from matplotlib.patches import Patch

from . import figure as fg
from . import readers as rd
from .figure import plt
from .readers import to_float as number

PROG = "tools/plot speed"


def classes_present(rows):
    shown = [rd.shown_class(r) for r in rows]
    return [c for c in fg.CLASS_ORDER if c in shown] + sorted(set(shown) - set(fg.CLASS_ORDER))


def class_handles(rows):
    fr = rd.class_fractions(rows, shown=True)
    return [Patch(color=fg.class_colour(c), label=f"{c} {100 * fr[c]:.1f}%") for c in classes_present(rows)]


def one_axis(ax, a, key, rows, speed):
    fac, unit = fg.display_scale(key)
    x = [number(r[key]) * fac for r in rows]
    err = [number(r["speed_stderr_m_s"]) for r in rows]
    ax.errorbar(x, speed, yerr=[0 if math.isnan(e) else e for e in err], fmt="none", ecolor="0.6", lw=0.8)
    for c in classes_present(rows):
        pts = [(xi, s) for xi, s, r in zip(x, speed, rows) if rd.shown_class(r) == c]
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o", color=fg.class_colour(c), mec="k", mew=0.3, ms=4.5,
                ls="none", label=c)
    ax.axhline(0, color="0.3", lw=0.6)
    ax.set_xlabel(fg.label(key, unit=unit))
    ax.set_ylabel(fg.column_label("speed_m_s"))
    if fg.log_axis(a.logx, sorted(set(x))):
        ax.set_xscale("log")
    if a.logy == "yes":
        ax.set_yscale("symlog", linthresh=max(1e-12, min((abs(s) for s in speed if s), default=1e-6)))
    ax.legend(handles=class_handles(rows), loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8, frameon=False,
              title="motion class")


def two_axes(fig, axs, a, kx, ky, rows, speed):
    ax, axc = axs
    (xfac, xunit), (yfac, yunit) = fg.display_scale(kx), fg.display_scale(ky)
    xs = sorted({number(r[kx]) for r in rows})
    ys = sorted({number(r[ky]) for r in rows})
    xlog, ylog = fg.log_axis(a.logx, xs), fg.log_axis(a.logy, ys)
    if (xlog and xs[0] <= 0) or (ylog and ys[0] <= 0):
        rd.fail(PROG, f"{a.csv}: a log axis needs positive values")
    xi, yi = {v: i for i, v in enumerate(xs)}, {v: i for i, v in enumerate(ys)}
    grid = np.full((len(ys), len(xs)), np.nan)
    present = classes_present(rows)
    cidx = {c: i for i, c in enumerate(present)}
    cgrid = np.full(grid.shape, np.nan)
    for r, s in zip(rows, speed):
        j, i = xi[number(r[kx])], yi[number(r[ky])]
        grid[i, j] = s
        cgrid[i, j] = cidx[rd.shown_class(r)]
    finite = [s for s in speed if not math.isnan(s)]
    if not finite:
        rd.fail(PROG, f"{a.csv}: every speed is empty (friction not modelled in this study)")
    top = max(abs(min(finite)), abs(max(finite)), 1e-300)
    xe, ye = fg.cell_edges(xs, xlog) * xfac, fg.cell_edges(ys, ylog) * yfac
    mesh = ax.pcolormesh(xe, ye, np.ma.masked_invalid(grid), cmap="RdBu_r",
                         norm=TwoSlopeNorm(vmin=-top, vcenter=0.0, vmax=top), shading="flat")
    fig.colorbar(mesh, ax=ax, label=fg.column_label("speed_m_s"), location="left", pad=0.16)
    axc.pcolormesh(xe, ye, np.ma.masked_invalid(cgrid), cmap=ListedColormap([fg.class_colour(c) for c in present]),
                   norm=BoundaryNorm(np.arange(len(present) + 1) - 0.5, len(present)), shading="flat")
    periodic = [r["class"] == "periodic" for r in rows]
    gait = [r.get("gait_repeats") == "true" for r in rows]
    px = [number(r[kx]) * xfac for r, q, g in zip(rows, periodic, gait) if q and g]
    py = [number(r[ky]) * yfac for r, q, g in zip(rows, periodic, gait) if q and g]
    ax.plot(px, py, ".", color="black", ms=3, label="periodic, gait repeats")
    qx = [number(r[kx]) * xfac for r, q, g in zip(rows, periodic, gait) if q and not g]
    qy = [number(r[ky]) * yfac for r, q, g in zip(rows, periodic, gait) if q and not g]
    ax.plot(qx, qy, "o", mfc="none", mec="black", ms=4, lw=0.5, label="periodic, surge drifts")
    for axis in axs:
        axis.set_xlabel(fg.label(kx, unit=xunit))
        axis.set_xlim(xe[0], xe[-1])
        axis.set_ylim(ye[0], ye[-1])
        if xlog:
            axis.set_xscale("log")
        if ylog:
            axis.set_yscale("log")
    ax.set_ylabel(fg.label(ky, unit=yunit))
    ax.set_title("mean forward speed", fontsize=9)
    axc.set_title("motion class", fontsize=9)
    for m in a.mark:
        mx, my, mark_label = fg.parse_mark(PROG, m)
        if a.swap:
            mx, my = my, mx
        fx = fg.axis_fraction(mx * xfac, xe[0], xe[-1], xlog) if mark_label else 0.0
        for axis in axs:
            fg.draw_mark(axis, mx * xfac, my * yfac, mark_label, fx)
    if px or qx:
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8, frameon=False, ncol=2)
    axc.legend(handles=class_handles(rows), loc="upper center", bbox_to_anchor=(0.5, -0.12), fontsize=8,
               frameon=False, ncol=3)


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="sweep CSV with a speed_m_s column (gallop sweep, format 5)")
    fg.add_figure_args(p, mark=True, swap=True)
    fg.add_log_arg(p, "x")
    fg.add_log_arg(p, "y")
    fg.add_slice_arg(p)
    a = p.parse_args(argv)
    fg.check_out(PROG, a)
    try:
        meta, csv_axes, rows = rd.read_sweep(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    if not rows or "speed_m_s" not in rows[0]:
        rd.fail(PROG, f"{a.csv}: no speed_m_s column (a sweep CSV of format 5 or later has it)")
    axes, rows, taken = fg.sliced_numeric_axes(PROG, a.csv, csv_axes, rows, a.slice, "speed")
    speed = [number(r["speed_m_s"]) for r in rows]
    at = f" at {fg.slice_text(taken)}" if taken else ""
    title = a.title or fg.study_title(meta, a.csv, csv_axes, f"{len(rows)} points{at}")
    if len(axes) == 1:
        fig, ax = plt.subplots(figsize=(8.4, 5.0))
        one_axis(ax, a, axes[0], rows, speed)
    else:
        fig, axs = plt.subplots(1, 2, figsize=(13.5, 6.0), sharex=True, sharey=True)
        kx, ky = (axes[1], axes[0]) if a.swap else (axes[0], axes[1])
        two_axes(fig, axs, a, kx, ky, rows, speed)
    sub = fg.provenance_subtitle(meta)
    fig.suptitle(title + (f"\n{sub}" if sub and not a.title else ""), fontsize=10)
    fg.finish(fig, a, PROG)
    return 0
