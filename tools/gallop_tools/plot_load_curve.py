"""Plot the load curve of a gallop sweep over load.force (CSV format 7).

  tools/plot load-curve SWEEP.csv --out curve.png [--title T] [--slice KEY=VALUE]... [--describe]

The sweep has load.force as its one axis (others sliced with --slice). Drawn: the mean
speed (speed_m_s, with its standard error) and the output power (output_power_w = load x
speed, with its error) against the load; with an efficiency column, the efficiency too.
Printed (and marked): the stall force, where the speed line crosses zero, interpolated
linearly between the two loads that bracket the first sign change (with the error the
speed errors there give it), and the largest output power with the load it is at (the
vertex of the parabola through the largest sampled point and its two neighbours, and the
largest sampled point itself). load.force pushes the body toward -x, so a positive load
opposes the forward motion and positive output power is delivered.
"""
import argparse
import math

from . import figure as fg
from . import readers as rd
from .figure import plt
from .readers import to_float as number

PROG = "tools/plot load-curve"
KEY = "load.force"


def stall_force(loads, speeds, errors):
    """The load where the speed first crosses zero, linearly interpolated, and its standard
    error from the two bracketing speeds' errors; None when the speed never changes sign."""
    pts = [(f, v, e) for f, v, e in zip(loads, speeds, errors) if not math.isnan(v)]
    for (f0, v0, e0), (f1, v1, e1) in zip(pts, pts[1:]):
        if v0 == 0:
            return f0, 0.0
        if v0 * v1 < 0:
            slope = (v1 - v0) / (f1 - f0)
            f = f0 - v0 / slope
            w = (f - f0) / (f1 - f0)  # dF/dv0 = -(1 - w) / slope, dF/dv1 = -w / slope
            e0 = 0.0 if math.isnan(e0) else e0
            e1 = 0.0 if math.isnan(e1) else e1
            return f, math.hypot((1 - w) * e0, w * e1) / abs(slope)
    if pts and pts[-1][1] == 0:
        return pts[-1][0], 0.0
    return None


def max_power(loads, powers):
    """(load, power) of the largest sampled output power, and the vertex of the parabola
    through it and its neighbours (the sampled point again at an end of the curve)."""
    pts = [(f, p) for f, p in zip(loads, powers) if not math.isnan(p)]
    if not pts:
        return None, None
    i = max(range(len(pts)), key=lambda k: pts[k][1])
    sampled = pts[i]
    if i == 0 or i == len(pts) - 1:
        return sampled, sampled
    (x0, y0), (x1, y1), (x2, y2) = pts[i - 1], pts[i], pts[i + 1]
    den = (x0 - x1) * (x0 - x2) * (x1 - x2)
    a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
    b = (x2 * x2 * (y0 - y1) + x1 * x1 * (y2 - y0) + x0 * x0 * (y1 - y2)) / den
    c = (x1 * x2 * (x1 - x2) * y0 + x2 * x0 * (x2 - x0) * y1 + x0 * x1 * (x0 - x1) * y2) / den
    if not a < 0:
        return sampled, sampled
    xv = -b / (2 * a)
    return sampled, (xv, c - b * b / (4 * a))


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", help="sweep CSV over load.force (gallop sweep, format 7)")
    fg.add_figure_args(p)
    fg.add_slice_arg(p)
    a = p.parse_args(argv)
    fg.check_out(PROG, a)
    try:
        meta, csv_axes, rows = rd.read_sweep(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    if KEY not in csv_axes:
        rd.fail(PROG, f"{a.csv}: no {KEY} axis (a load curve is a sweep over {KEY})")
    if not rows or "output_power_w" not in rows[0]:
        rd.fail(PROG, f"{a.csv}: no output_power_w column (a sweep CSV of format 7 or later has it)")
    axes, rows, taken = fg.apply_slices(PROG, a.csv, csv_axes, rows, a.slice, 1)
    if axes != [KEY]:
        rd.fail(PROG, f"{a.csv}: slice every axis but {KEY} (--slice KEY=VALUE)")
    rows = sorted(rows, key=lambda r: number(r[KEY]))
    F = [number(r[KEY]) for r in rows]
    v = [number(r["speed_m_s"]) for r in rows]
    ve = [number(r["speed_stderr_m_s"]) for r in rows]
    P = [number(r["output_power_w"]) for r in rows]
    Pe = [number(r["output_power_stderr_w"]) for r in rows]
    if all(math.isnan(s) for s in v):
        rd.fail(PROG, f"{a.csv}: every speed is empty (friction not modelled in this study)")
    eff_col = "efficiency" if "efficiency" in rows[0] else None
    eff = [number(r[eff_col]) for r in rows] if eff_col else []
    show_eff = eff_col and any(not math.isnan(e) for e in eff)

    stall = stall_force(F, v, ve)
    sampled, vertex = max_power(F, P)
    if stall:
        print(f"stall force {stall[0]:.5g} N +/- {stall[1]:.2g} (the speed crosses zero; linear between samples)")
    else:
        print("stall force: the speed does not cross zero over the sampled loads")
    if sampled:
        print(f"maximum output power {vertex[1]:.5g} W at {vertex[0]:.5g} N (parabola through the largest sample; "
              f"largest sample {sampled[1]:.5g} W at {sampled[0]:.5g} N)")
    if show_eff:
        best = max((e, f) for f, e in zip(F, eff) if not math.isnan(e))
        print(f"maximum efficiency {best[0]:.4g} at {best[1]:.5g} N (largest sample; input power "
              f"{number(rows[0]['input_power_w']):.4g} W)")
    free = [s for f, s in zip(F, v) if f == 0]
    if free:
        print(f"free speed {free[0]:.5g} m/s (load 0)")

    ncol = 3 if show_eff else 2
    fig, axs = plt.subplots(1, ncol, figsize=(5.0 * ncol + 1.2, 4.8))
    fig.subplots_adjust(wspace=0.38)
    ax, axp = axs[0], axs[1]
    zero = lambda es: [0 if math.isnan(e) else e for e in es]  # noqa: E731
    ax.errorbar(F, v, yerr=zero(ve), fmt="o-", ms=4, lw=1, capsize=2, color="tab:blue", label="mean speed")
    ax.axhline(0, color="0.3", lw=0.6)
    ax.set_ylabel(fg.column_label("speed_m_s"))
    axp.errorbar(F, P, yerr=zero(Pe), fmt="o-", ms=4, lw=1, capsize=2, color="tab:red", label="output power")
    axp.axhline(0, color="0.3", lw=0.6)
    axp.set_ylabel(fg.column_label("output_power_w"))
    if stall:
        for axis in (ax, axp):
            axis.axvline(stall[0], color="0.4", ls="--", lw=0.8, label=f"stall {stall[0]:.4g} N")
    if vertex:
        axp.plot([vertex[0]], [vertex[1]], "*", color="k", ms=9, label=f"max {vertex[1]:.3g} W at {vertex[0]:.3g} N")
    if show_eff:
        axe = axs[2]
        axe.plot(F, eff, "o-", ms=4, lw=1, color="tab:green", label="efficiency")
        axe.axhline(0, color="0.3", lw=0.6)
        axe.set_ylabel(fg.column_label(eff_col))
    for axis in axs:
        axis.set_xlabel(fg.label(KEY))
        axis.legend(loc="upper center", bbox_to_anchor=(0.5, -0.16), fontsize=8, frameon=False)
    at = f" at {fg.slice_text(taken)}" if taken else ""
    title = a.title or fg.study_title(meta, a.csv, csv_axes, f"load curve, {len(rows)} loads{at}")
    sub = fg.provenance_subtitle(meta)
    fig.suptitle(title + (f"\n{sub}" if sub and not a.title else ""), fontsize=10)
    fg.finish(fig, a, PROG)
    return 0
