"""results/nominal/summary.csv: one row per nominal run, from its simulate JSON and (for the
heave-only runs) its lyapunov-check JSON.

    tools/plot nominal-summary DIR IMPACTS     (reads DIR/NAME.json, writes DIR/summary.csv)

NAME runs over heave_e0.3 ... pitch_e0.9 (tools/results.sh nominal makes them); IMPACTS is
the requested kept count (`complete` says whether a run kept all of them). Standard
library only.
"""
import argparse
import json
import os

from . import readers as rd

PROG = "tools/plot nominal-summary"
# class: out_of_model for a pitch run past the small-angle bound; equations_class: what
# the small-angle equations did there (the Lyapunov and Floquet columns are of it).
COLUMNS = ["run", "model_pitch", "restitution", "class", "equations_class", "period", "cycles", "kept", "run_end",
           "complete", "lyapunov_per_impact", "lyapunov_error", "lyapunov_per_period", "lyapunov_spectrum",
           "lyapunov_check_exact", "lyapunov_check_bouncing_ball", "max_height_m", "simulated_s", "impacts_total",
           "floquet_modulus_max", "max_pitch_rad", "max_pitch_run_rad", "small_angle_limit_rad"]


def fmt(v):
    return "" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))


def row(out, body, e, impacts):
    name = f"{body}_e{e}"
    with open(os.path.join(out, name + ".json")) as f:
        j = json.load(f)
    chk = {}
    p = os.path.join(out, name + "_lyapunov_check.json")
    if os.path.exists(p):
        with open(p) as f:
            chk = json.load(f)
    return [name, "true" if body == "pitch" else "false", e, j["class"], j["equations"]["class"],
            j["period"], j["cycles"], j["kept"],
            j.get("run_end", ""), "yes" if j["kept"] == impacts else "no", fmt(j["lyapunov"]),
            fmt(j["lyapunov_error"]), fmt(j["lyapunov_per_period"]),
            " ".join(fmt(x) for x in j["lyapunov_spectrum"]), fmt(chk.get("exact")),
            fmt(chk.get("bouncing_ball")), fmt(j["max_height_m"]), fmt(j["simulated_s"]), j["impacts"],
            fmt(j["floquet_modulus_max"]), fmt(j["max_pitch_rad"]), fmt(j["max_pitch_run_rad"]),
            fmt(j["small_angle_limit_rad"])]


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("dir", help="results/nominal (the runs' JSON files)")
    p.add_argument("impacts", type=int, help="impacts each run was asked to keep")
    a = p.parse_args(argv)
    try:
        rows = [row(a.dir, body, e, a.impacts) for body in ("heave", "pitch") for e in ("0.3", "0.6", "0.9")]
    except (OSError, ValueError, KeyError) as err:
        rd.fail(PROG, f"{a.dir}: {err}")
    with open(os.path.join(a.dir, "summary.csv"), "w") as f:
        f.write(",".join(COLUMNS) + "\n")
        for r in rows:
            f.write(",".join(str(x) for x in r) + "\n")
    return 0
