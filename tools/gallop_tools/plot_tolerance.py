"""Plot the tolerance robustness of a gallop sweep CSV (a study with a [tolerance] table).

  tools/plot tolerance SWEEP.csv --out tol.png [--robust 0.2] [--title T] [--swap] [--slice KEY=VALUE]...

Each grid point ran its perturbed designs (the study's keys at +/- their deltas); the CSV
has the speed's min and max over the point and those designs and the share of them that
keep the point's class (periodic: the same P/K). Two axes, three maps: the mean forward
speed (diverging, as `tools/plot speed`), each robust point dotted (its speed range
max - min within --robust, default 20 %, of |speed|), the fastest robust one a diamond
and the fastest of all ringed; the relative speed range (max - min) / |speed| (capped at
100 %); the class-kept share. One axis: the speed with its min-max range as a bar, and
the class-kept share below. A sweep of more axes is drawn at one grid value of each
extra axis (--slice KEY=VALUE, the nearest value). --describe prints the figure and the
fastest robust and fastest points as JSON.
"""
import argparse
import math

import numpy as np
from matplotlib.colors import TwoSlopeNorm

from . import figure as fg
from . import readers as rd
from .figure import plt
from .readers import to_float as number
from .tolerance_summary import fastest, point_summary, relative_range

PROG = "tools/plot tolerance"
NEEDED = ("tolerance_speed_min_m_s", "tolerance_speed_max_m_s", "tolerance_class_kept")


def tolerance_text(meta):
    """The `# tolerance:` note in words: 'tolerance feet.positions[0] +/- 0.5 mm, ... (one at a time, 6 designs)'."""
    words = meta.get("tolerance", "").split()
    info = dict(w.split("=", 1) for w in words if "=" in w and "+/-" not in w)
    keys = []
    for w in words:
        key, sep, delta = w.partition("=+/-")
        if sep:
            fac, unit = fg.display_scale(fg.split_element(key)[0])
            keys.append(f"{key} +/- {float(delta) * fac:g} {unit if unit not in ('1', '-') else ''}".rstrip())
    if not keys:
        return "tolerance"
    how = info.get("designs", "").replace("_", " ")
    return f"tolerance {', '.join(keys)} ({how}, {info.get('count', '?')} designs)"


def one_axis(axs, a, key, rows):
    ax, axk = axs
    fac, unit = fg.display_scale(key)
    x = np.array([number(r[key]) * fac for r in rows])
    s = np.array([number(r["speed_m_s"]) for r in rows])
    lo = np.array([number(r["tolerance_speed_min_m_s"]) for r in rows])
    hi = np.array([number(r["tolerance_speed_max_m_s"]) for r in rows])
    ax.vlines(x, lo, hi, color="0.55", lw=2.5, label="speed range over the tolerance")
    for c in [c for c in fg.CLASS_ORDER if c in {rd.shown_class(r) for r in rows}]:
        m = np.array([rd.shown_class(r) == c for r in rows])
        ax.plot(x[m], s[m], "o", color=fg.class_colour(c), mec="k", mew=0.3, ms=4.5, ls="none", label=c)
    ax.axhline(0, color="0.3", lw=0.6)
    ax.set_ylabel(fg.column_label("speed_m_s"))
    axk.plot(x, [number(r["tolerance_class_kept"]) for r in rows], "o-", color="#2171B5", ms=3.5, lw=0.8)
    axk.set_ylim(-0.05, 1.05)
    axk.set_ylabel(fg.with_unit("class kept", fg.column_unit("tolerance_class_kept")))
    axk.set_xlabel(fg.label(key, unit=unit))
    if fg.log_axis(a.logx, sorted(set(x))):
        for axis in axs:
            axis.set_xscale("log")
    ax.legend(loc="upper left", bbox_to_anchor=(1.01, 1), fontsize=8, frameon=False)


def grid_of(rows, kx, ky, value):
    xs, ys = sorted({number(r[kx]) for r in rows}), sorted({number(r[ky]) for r in rows})
    xi, yi = {v: i for i, v in enumerate(xs)}, {v: i for i, v in enumerate(ys)}
    g = np.full((len(ys), len(xs)), np.nan)
    for r in rows:
        g[yi[number(r[ky])], xi[number(r[kx])]] = value(r)
    return xs, ys, g


def two_axes(fig, axs, a, kx, ky, rows):
    (xfac, xunit), (yfac, yunit) = fg.display_scale(kx), fg.display_scale(ky)
    xs, ys, speed = grid_of(rows, kx, ky, lambda r: number(r["speed_m_s"]))
    _, _, rel = grid_of(rows, kx, ky, relative_range)
    _, _, kept = grid_of(rows, kx, ky, lambda r: number(r["tolerance_class_kept"]))
    xlog, ylog = fg.log_axis(a.logx, xs), fg.log_axis(a.logy, ys)
    if (xlog and xs[0] <= 0) or (ylog and ys[0] <= 0):
        rd.fail(PROG, f"{a.csv}: a log axis needs positive values")
    if np.all(np.isnan(speed)):
        rd.fail(PROG, f"{a.csv}: every speed is empty (friction not modelled in this study)")
    xe, ye = fg.cell_edges(xs, xlog) * xfac, fg.cell_edges(ys, ylog) * yfac
    top = max(np.nanmax(np.abs(speed)), 1e-300)
    m0 = axs[0].pcolormesh(xe, ye, np.ma.masked_invalid(speed), cmap="RdBu_r",
                           norm=TwoSlopeNorm(vmin=-top, vcenter=0.0, vmax=top), shading="flat")
    fig.colorbar(m0, ax=axs[0], label=fg.column_label("speed_m_s"), location="bottom", pad=0.14)
    m1 = axs[1].pcolormesh(xe, ye, np.ma.masked_invalid(np.minimum(rel, 1.0)), cmap="magma_r", vmin=0, vmax=1,
                           shading="flat")
    fig.colorbar(m1, ax=axs[1], location="bottom", pad=0.14,
                 label="relative speed range (max - min) / |speed|, capped at 1 [-]")
    m2 = axs[2].pcolormesh(xe, ye, np.ma.masked_invalid(kept), cmap="viridis", vmin=0, vmax=1, shading="flat")
    fig.colorbar(m2, ax=axs[2], location="bottom", pad=0.14,
                 label=fg.column_label("tolerance_class_kept", "share keeping the class"))
    robust = [r for r in rows if relative_range(r) <= a.robust]
    axs[0].plot([number(r[kx]) * xfac for r in robust], [number(r[ky]) * yfac for r in robust], ".", color="black",
                ms=3, label=f"robust: speed range within {100 * a.robust:g} %")
    best, best_robust = fastest(rows), fastest(rows, a.robust)
    if best is not None:
        axs[0].plot([number(best[kx]) * xfac], [number(best[ky]) * yfac], "o", mfc="none", mec="#FF00FF", mew=1.5,
                    ms=9, ls="none", label="fastest")
    if best_robust is not None:
        axs[0].plot([number(best_robust[kx]) * xfac], [number(best_robust[ky]) * yfac], "D", mfc="#00CFFF", mec="k",
                    ms=8, ls="none", label="fastest robust")
    for axis in axs:
        axis.set_xlabel(fg.label(kx, unit=xunit))
        axis.set_xlim(xe[0], xe[-1])
        axis.set_ylim(ye[0], ye[-1])
        if xlog:
            axis.set_xscale("log")
        if ylog:
            axis.set_yscale("log")
    axs[0].set_ylabel(fg.label(ky, unit=yunit))
    axs[0].set_title("mean forward speed", fontsize=9)
    axs[1].set_title("relative speed range over the tolerance", fontsize=9)
    axs[2].set_title("share of perturbed designs keeping the class", fontsize=9)
    for m in a.mark:
        mx, my, mark_label = fg.parse_mark(PROG, m)
        if a.swap:
            mx, my = my, mx
        fx = fg.axis_fraction(mx * xfac, xe[0], xe[-1], xlog) if mark_label else 0.0
        for axis in axs:
            fg.draw_mark(axis, mx * xfac, my * yfac, mark_label, fx)
    axs[0].legend(loc="upper left", bbox_to_anchor=(0.0, -0.42), fontsize=8, frameon=False, ncol=1)


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="sweep CSV of a study with a [tolerance] table")
    fg.add_figure_args(p, mark=True, swap=True)
    fg.add_log_arg(p, "x")
    fg.add_log_arg(p, "y")
    fg.add_slice_arg(p)
    p.add_argument("--robust", type=float, default=0.2,
                   help="a point is robust when its speed range is within this share of |speed| (default 0.2)")
    a = p.parse_args(argv)
    fg.check_out(PROG, a)
    if not (a.robust >= 0 and math.isfinite(a.robust)):
        rd.fail(PROG, f"--robust {a.robust}: expected a share >= 0")
    try:
        meta, csv_axes, rows = rd.read_sweep(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    missing = [c for c in ("speed_m_s",) + NEEDED if not rows or c not in rows[0]]
    if missing:
        rd.fail(PROG, f"{a.csv}: no {missing[0]} column (a study with a [tolerance] table writes it)")
    axes, rows, taken = fg.sliced_numeric_axes(PROG, a.csv, csv_axes, rows, a.slice, "tolerance")
    at = f" at {fg.slice_text(taken)}" if taken else ""
    title = a.title or fg.study_title(meta, a.csv, csv_axes, f"{len(rows)} points{at},\n{tolerance_text(meta)}")
    if len(axes) == 1:
        fig, axs = plt.subplots(2, 1, figsize=(8.4, 6.4), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
        one_axis(axs, a, axes[0], rows)
    else:
        fig, axs = plt.subplots(1, 3, figsize=(17.0, 6.8), sharex=True, sharey=True)
        kx, ky = (axes[1], axes[0]) if a.swap else (axes[0], axes[1])
        two_axes(fig, axs, a, kx, ky, rows)
    sub = fg.provenance_subtitle(meta)
    text = title + (f"\n{sub}" if sub and not a.title else "")
    fig.suptitle(text, fontsize=10, y=0.98 + 0.025 * text.count("\n"))  # above the panel titles
    if a.out:
        fg.save_figure(fig, a.out, a.dpi, PROG)
    if a.describe:
        import json
        d = fg.describe(fig)
        d["fastest"] = point_summary(fastest(rows), axes)
        d["fastest_robust"] = point_summary(fastest(rows, a.robust), axes)
        d["robust_points"] = sum(1 for r in rows if relative_range(r) <= a.robust)
        print(json.dumps(d, indent=1, allow_nan=True))
    return 0
