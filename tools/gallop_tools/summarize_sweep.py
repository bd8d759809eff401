"""Class fractions and the commonest periods of gallop sweep CSVs, as Markdown.

    tools/plot summary CSV...     (standard library only)

For each CSV: points, the fraction of points in each class, the most common
P/K (impacts / drive periods) of the periodic points, and the range of the
feet's Gamma (gamma_0 column). Needs only the Python standard library.

A heave + pitch map lists out_of_model apart: points whose pitch passed the
small-angle bound somewhere in the run, where the model says nothing about a
crawler; the other classes' fractions are then also given among the points
that stayed within the bound.
"""
import argparse
import math
import os

from . import readers as rd

PROG = "tools/plot summary"

OUT_OF_MODEL = "out_of_model"


def summarize(path, top=6):
    meta, axes, rows = rd.read_sweep(path)
    n = len(rows)
    out = [f"### {os.path.basename(path)}", "",
           f"{n} points (of {meta.get('points', '?')}, shard {meta.get('shard', '?')}), axes: {', '.join(axes)}", ""]
    fr = rd.class_fractions(rows)
    out.append("| class | points | fraction |")
    out.append("|---|---:|---:|")
    for c, f in fr.items():
        out.append(f"| {c} | {round(f * n)} | {100 * f:.1f}% |")
    oom = fr.get(OUT_OF_MODEL, 0)
    if oom:
        inside = n - round(oom * n)
        out.append("")
        out.append(f"{OUT_OF_MODEL}: the pitch passed the small-angle bound somewhere in the run, so the "
                   "small-angle equations say nothing about a crawler there (their P/K, Lyapunov and Floquet "
                   "numbers describe the equations only).")
        if inside:
            out.append("Among the " + str(inside) + " points within the bound: " +
                       ", ".join(f"{c} {100 * f / (1 - oom):.1f}%" for c, f in fr.items() if c != OUT_OF_MODEL) + ".")
    pk = {}
    for r in rows:
        if r["class"] == "periodic":
            k = f"{r['period']}/{r['cycles']}"
            pk[k] = pk.get(k, 0) + 1
    if pk:
        best = sorted(pk.items(), key=lambda kv: -kv[1])[:top]
        out.append("")
        out.append("commonest periodic P/K: " + ", ".join(f"{k} ({100 * c / n:.1f}%)" for k, c in best))
    g = [rd.to_float(r.get("gamma_0", "")) for r in rows]
    g = [x for x in g if not math.isnan(x)]
    if g:
        out.append("")
        out.append(f"gamma_0 from {min(g):.3g} to {max(g):.3g}")
    out.append("")
    return "\n".join(out)


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("csv", nargs="+", help="sweep CSV(s)")
    a = p.parse_args(argv)
    for path in a.csv:
        try:
            print(summarize(path))
        except rd.InputError as e:
            rd.fail(PROG, str(e))
    return 0
