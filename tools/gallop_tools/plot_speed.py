"""Plot the forward speed of a gallop sweep CSV (CSV format 5: friction).

  tools/plot speed SWEEP.csv --out speed.png [--title T] [--swap]

Two axes: the mean forward speed (speed_m_s, along the stator's +x) as a diverging
colour map over the grid, each cell marked where the vertical motion is periodic (a
dot: the gait repeats with it; a ring: the vertical motion repeats but the surge
drifts). One axis: the speed with its standard error against the axis, periodic points
filled. Points where friction is not modelled (empty speed) stay blank.
"""
import argparse
import math

from matplotlib.colors import TwoSlopeNorm

from . import figure as fg
from . import readers as rd
from .figure import plt
from .readers import to_float as number

PROG = "tools/plot speed"


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="sweep CSV with a speed_m_s column (gallop sweep, format 5)")
    fg.add_figure_args(p, mark=True, swap=True)
    a = p.parse_args(argv)
    try:
        meta, axes, rows = rd.read_sweep(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    if not rows or "speed_m_s" not in rows[0]:
        rd.fail(PROG, f"{a.csv}: no speed_m_s column (a sweep CSV of format 5 or later has it)")
    if len(axes) not in (1, 2):
        rd.fail(PROG, f"{a.csv}: {len(axes)} axes; a speed plot takes one or two")
    speed = [number(r["speed_m_s"]) for r in rows]
    periodic = [r["class"] == "periodic" for r in rows]
    gait = [r.get("gait_repeats") == "true" for r in rows]
    title = a.title or f"{a.csv}: forward speed, {len(rows)} points"
    fig, ax = plt.subplots(figsize=(7.2, 5.4))
    if len(axes) == 1:
        x = [number(r[axes[0]]) for r in rows]
        err = [number(r["speed_stderr_m_s"]) for r in rows]
        ax.errorbar(x, speed, yerr=[0 if math.isnan(e) else e for e in err], fmt="none", ecolor="0.6", lw=0.8)
        ax.plot([xi for xi, q in zip(x, periodic) if not q], [s for s, q in zip(speed, periodic) if not q], "o",
                mfc="white", mec="#0072B2", ms=4, label="not periodic")
        ax.plot([xi for xi, q in zip(x, periodic) if q], [s for s, q in zip(speed, periodic) if q], "o",
                color="#D55E00", ms=4, label="vertically periodic")
        ax.axhline(0, color="0.3", lw=0.6)
        ax.set_xlabel(fg.label(axes[0]))
        ax.set_ylabel("mean forward speed (m/s)")
        if fg.is_log_spaced(sorted(set(x))):
            ax.set_xscale("log")
        ax.legend(frameon=False)
    else:
        kx, ky = (axes[1], axes[0]) if a.swap else (axes[0], axes[1])
        xs = sorted({number(r[kx]) for r in rows})
        ys = sorted({number(r[ky]) for r in rows})
        grid = [[math.nan] * len(xs) for _ in ys]
        for r, s in zip(rows, speed):
            grid[ys.index(number(r[ky]))][xs.index(number(r[kx]))] = s
        finite = [s for s in speed if not math.isnan(s)]
        if not finite:
            rd.fail(PROG, f"{a.csv}: every speed is empty (friction not modelled in this study)")
        top = max(abs(min(finite)), abs(max(finite)), 1e-300)
        norm = TwoSlopeNorm(vmin=-top, vcenter=0.0, vmax=top)

        mesh = ax.pcolormesh(fg.cell_edges(xs, False), fg.cell_edges(ys, False), grid, cmap="RdBu_r", norm=norm,
                             shading="flat")
        fig.colorbar(mesh, ax=ax, label="mean forward speed (m/s, +x)")
        px = [number(r[kx]) for r, q, g in zip(rows, periodic, gait) if q and g]
        py = [number(r[ky]) for r, q, g in zip(rows, periodic, gait) if q and g]
        ax.plot(px, py, ".", color="black", ms=3, label="periodic, gait repeats")
        qx = [number(r[kx]) for r, q, g in zip(rows, periodic, gait) if q and not g]
        qy = [number(r[ky]) for r, q, g in zip(rows, periodic, gait) if q and not g]
        ax.plot(qx, qy, "o", mfc="none", mec="black", ms=4, lw=0.5, label="periodic, surge drifts")
        ax.set_xlabel(fg.label(kx))
        ax.set_ylabel(fg.label(ky))
        if fg.is_log_spaced(xs):
            ax.set_xscale("log")
        if fg.is_log_spaced(ys):
            ax.set_yscale("log")
        for m in a.mark:
            mx, my, mark_label = fg.parse_mark(PROG, m)
            if a.swap:
                mx, my = my, mx
            xlog = fg.is_log_spaced(xs)
            fg.draw_mark(ax, mx, my, mark_label, fg.axis_fraction(mx, xs[0], xs[-1], xlog) if mark_label else 0.0)
        if px or qx:
            ax.legend(frameon=False, loc="upper right", fontsize=8)
    ax.set_title(title, fontsize=10)
    sub = fg.provenance_subtitle(meta)
    if sub:
        fig.text(0.01, 0.005, sub, fontsize=6, color="0.35", va="bottom")
    fg.save_figure(fig, a.out, a.dpi, PROG)
    return 0
