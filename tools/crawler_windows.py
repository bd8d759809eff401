#!/usr/bin/env python3
"""Stable period-1 windows of the nominal crawler near its operating drive (issue 12).

    /usr/bin/python3 tools/crawler_windows.py [--gallop build/gallop] [--out results/continuation]
                                              [--samples 12]

For e = 0.3, 0.6, 0.9 (heave-only nominal crawler, drive.voltage 29-31 V) and each foot i,
the single-foot gait 1/K (one impact of foot i every K drive periods) has, in the table
limit of model.md s.4 with foot i's Gamma_i = gamma_i V, a stable window
Gamma_K <= Gamma_i <= Gamma_K,PD, i.e. in volts [Gamma_K, Gamma_K,PD] / gamma_i, for every K
with a window inside 29-31 V. For `--samples` K evenly spread over that range the script
continues the orbit (gallop continue --orbit 1/K) from the middle of the estimated window
down and up, and takes the window as the stretch of stable branch between the special
points found on either side (fold, flip, or grazing where the other foot interferes).
Each window is confirmed by `gallop simulate` released on the branch's orbit (just after
its impact): periodic 1/K in the middle of the window, not 1/K at the flip plus three
widths. The share of 29-31 V covered by stable single-foot gaits is the mean sampled
width times the number of windows in the range, over 2 V, for each foot; the table-limit
estimate sums the closed-form widths.

Writes OUT/windows.csv (one row per sampled window), OUT/summary.json and OUT/windows.png.
"""
import argparse
import csv
import json
import math
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gallop_csv as gc  # noqa: E402

V_LO, V_HI = 29.0, 31.0


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)}: exit {r.returncode}: {r.stderr.strip()}")
    return r.stdout


def closed_form(k, e):
    gk = k * math.pi * (1 - e) / (1 + e)
    b = 2 * (1 + e * e) / (1 + e) ** 2
    return gk, math.sqrt(gk * gk + b * b)


def branch_rows(path):
    return gc.read_branch(path)[1]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    p.add_argument("--gallop", default=os.path.join(root, "build", "gallop"))
    p.add_argument("--out", default=os.path.join(root, "results", "continuation"))
    p.add_argument("--samples", type=int, default=12)
    a = p.parse_args()
    os.makedirs(a.out, exist_ok=True)
    g = a.gallop
    modes = json.loads(run([g, "modes", "--json"]))
    feet = modes["feet"]
    omega = 2 * math.pi * modes["drive_frequency_hz"]
    scratch = os.path.join(a.out, "branch.tmp.csv")
    rows, summary = [], {"voltage_range_v": [V_LO, V_HI], "samples_per_foot": a.samples, "restitution": {}}
    for e in (0.3, 0.6, 0.9):
        base = ["--set", f"contact.restitution={e}"]
        per_e = {"feet": []}
        for i, foot in enumerate(feet):
            gamma_per_volt = foot["gamma"] / 30.0
            amp, psi = foot["amplitude_m"], foot["phase_rad"]
            k_lo = math.ceil(gamma_per_volt * V_LO * (1 + e) / (math.pi * (1 - e)))
            k_hi = math.floor(gamma_per_volt * V_HI * (1 + e) / (math.pi * (1 - e)))
            n_windows = k_hi - k_lo + 1
            table_sum = sum((closed_form(k, e)[1] - closed_form(k, e)[0]) / gamma_per_volt
                            for k in range(k_lo, k_hi + 1))
            ks = sorted({round(k_lo + (k_hi - k_lo) * (j + 0.5) / a.samples) for j in range(a.samples)})
            widths = []
            for k in ks:
                gk, gpd = closed_form(k, e)
                v_k, v_pd = gk / gamma_per_volt, gpd / gamma_per_volt
                w_est = v_pd - v_k
                mid = 0.5 * (v_k + v_pd)
                row = {"restitution": e, "foot": i, "K": k, "table_lower_v": repr(v_k), "table_upper_v": repr(v_pd),
                       "table_width_v": w_est}
                edges = {}
                start = None
                for side, to in (("lower", v_k - 2 * w_est), ("upper", v_pd + 2 * w_est)):
                    out = run([g, "continue", *base, "--vary", f"drive.voltage={mid!r}:{to!r}", "--orbit", f"1/{k}",
                               "--json", "--force", "--out", scratch])
                    j = json.loads(out)
                    if j["start"]["foot"] != i or not j["start"]["stable"]:
                        edges[side] = (None, "no stable foot-%d orbit at the middle" % i)
                        continue
                    pts = branch_rows(scratch)
                    start = start or pts[0]
                    # The first special point on the branch ends the stable stretch.
                    special = next((r for r in pts if r["special"]), None)
                    edges[side] = (float(special["value"]), special["special"]) if special else (None, "none")
                row["lower_v"], row["lower_kind"] = edges["lower"][0], edges["lower"][1]
                row["upper_v"], row["upper_kind"] = edges["upper"][0], edges["upper"][1]
                ok = row["lower_v"] is not None and row["upper_v"] is not None
                row["width_v"] = row["upper_v"] - row["lower_v"] if ok else None
                # Confirmation by simulation from the branch's orbit, released 1e-3 rad after its impact.
                inside = outside = ""
                if ok and start:
                    phi, vel = float(start["phase"]), float(start["velocity"])
                    inside = simulate(g, base, amp, psi, phi, vel, omega, mid)
                    outside = simulate(g, base, amp, psi, phi, vel, omega, v_pd + 3 * w_est)
                row["confirmed"] = inside == f"periodic 1/{k}" and outside != f"periodic 1/{k}"
                row["simulate_inside"], row["simulate_outside"] = inside, outside
                rows.append(row)
                if ok:
                    widths.append(row["width_v"])
                print(f"e={e} foot {i} K={k}: [{row['lower_v']}, {row['upper_v']}] ({row['lower_kind']}, "
                      f"{row['upper_kind']}) width {row['width_v']} (table {w_est:.4g}); simulate {inside} / {outside}",
                      file=sys.stderr)
            mean_w = sum(widths) / len(widths) if widths else 0.0
            per_e["feet"].append({"foot": i, "gamma_per_volt": gamma_per_volt, "K_range": [k_lo, k_hi],
                                  "windows_in_range": n_windows, "sampled": len(ks), "found": len(widths),
                                  "mean_width_v": mean_w, "table_mean_width_v": table_sum / n_windows,
                                  "share": mean_w * n_windows / (V_HI - V_LO),
                                  "table_share": table_sum / (V_HI - V_LO)})
        per_e["share"] = sum(f["share"] for f in per_e["feet"])
        per_e["table_share"] = sum(f["table_share"] for f in per_e["feet"])
        summary["restitution"][str(e)] = per_e
    os.remove(scratch)
    with open(os.path.join(a.out, "windows.csv"), "w", newline="") as f:
        f.write(f"# gallop crawler windows (tools/crawler_windows.py) samples={a.samples} voltage={V_LO}:{V_HI}\n")
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    with open(os.path.join(a.out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=2)
        f.write("\n")
    figure(rows, summary, os.path.join(a.out, "windows.png"))
    return 0


def release(amp, psi, phi, vel, omega, g=9.80665, dphase=1e-3):
    """The state just after the orbit's impact at phase phi: foot on the floor (Y = -u),
    advanced dphase rad in flight."""
    dt = dphase / omega
    y = -amp * math.sin(phi + psi) + vel * dt - 0.5 * g * dt * dt
    return y, vel - g * dt, (phi + dphase) % (2 * math.pi)


def simulate(g, base, amp, psi, phi, vel, omega, v):
    """gallop simulate at drive.voltage v released on the orbit: its class and P/K."""
    y, yd, ph = release(amp, psi, phi, vel, omega)
    j = json.loads(run([g, "simulate", *base, "--set", f"drive.voltage={v!r}", "--set", f"init.height={y!r}",
                        "--set", f"init.velocity={yd!r}", "--set", f"init.phase={ph!r}", "--json"]))
    return f"{j['class']} {j['period']}/{j['cycles']}"


def figure(rows, summary, path):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(11, 4.2))
    es = sorted(summary["restitution"], key=float)
    x = range(len(es))
    share = [100 * summary["restitution"][e]["share"] for e in es]
    table = [100 * summary["restitution"][e]["table_share"] for e in es]
    ax1.bar([i - 0.18 for i in x], share, 0.36, label="crawler (continuation)")
    ax1.bar([i + 0.18 for i in x], table, 0.36, label="table-limit estimate")
    ax1.set_xticks(list(x), [f"e = {e}" for e in es])
    ax1.set_ylabel("share of 29-31 V with a stable 1/K gait (%)")
    ax1.legend(frameon=False)
    for e, m in (("0.3", "o"), ("0.6", "s"), ("0.9", "^")):
        for foot, c in ((0, "C0"), (1, "C1")):
            pts = [r for r in rows if str(r["restitution"]) == e and r["foot"] == foot and r["width_v"]]
            ax2.plot([float(r["lower_v"]) for r in pts], [1e9 * r["width_v"] for r in pts], m, color=c, ms=5,
                     label=f"e = {e}, foot {foot}")
    ax2.set_xlabel("window's lower edge (V)")
    ax2.set_ylabel("window width (nV)")
    ax2.set_yscale("log")
    ax2.legend(fontsize=7, ncol=3, frameon=False, loc="upper center", bbox_to_anchor=(0.5, -0.16))
    fig.suptitle("nominal crawler, heave-only: stable single-foot period-1 windows near 30 V")
    fig.tight_layout()
    fig.savefig(path, dpi=140)


if __name__ == "__main__":
    sys.exit(main())
