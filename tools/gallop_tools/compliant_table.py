"""Markdown table of results/compliant/floors.csv beside the thesis' Paper II tables.

    tools/plot compliant-table results/compliant/floors.csv --out results/compliant/floors_table.md

One row per floor x body (heave-only, heave + pitch) x drive.amplitude_scale: the
vertical class, the duty cycle per foot (contact fraction, the thesis' Eq. 9,
t_contact / T, in %), the mean force while in contact (contact_force_mean_n /
contact_fraction), the time-mean force and the peak force, foot 0 / foot 1 (foot 0 at
x = 8.0 mm trails at the bending drive, the thesis' x_F; foot 1 at 23.1 mm leads, its
x_R: docs/model.md, conventions), and the
thesis' FEA (Table 3) and measured (Table 4) duty cycles and FEA forces for that floor.
Only the standard library: no matplotlib needed.
"""
import argparse
import sys

from . import readers as rd

PROG = "tools/plot compliant-table"

# Paper II, Table 3 (FEA; duty cycle x_F/x_R %, contact force x_F/x_R N) and
# Table 4 (measured duty cycle x_F/x_R %), per floor: foot 0 / foot 1.
FEA = {"delrin": ((15, 30), (0.8, 0.5)), "nylon": ((18, 33), (1.2, 0.8)), "plexiglas": ((30, 60), (2.7, 1.1))}
MEASURED = {"delrin": (32, 51), "nylon": (32, 51), "plexiglas": (32, 51)}
NOMINAL_FOOT_AMPLITUDE_UM = (2.71, 2.44)  # model.md s.2, amplitude_scale = 1


def num(r, k):
    return rd.to_float(r.get(k, ""))


def cls(r):
    if r["class"] == "periodic":
        return f"periodic {r['period']}/{r['cycles']}"
    return r["class"]


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("csv")
    ap.add_argument("--out", help="write here instead of standard output")
    a = ap.parse_args(argv)
    try:
        _, _, rows = rd.read_sweep(a.csv)
    except rd.InputError as e:
        rd.fail(PROG, str(e))
    need = ["floor.material", "model.pitch", "drive.amplitude_scale", "class", "contact_fraction_0",
            "contact_fraction_1", "contact_force_mean_n_0", "contact_force_mean_n_1", "contact_force_peak_n_0",
            "contact_force_peak_n_1"]
    if not rows or any(k not in rows[0] for k in need):
        rd.fail(PROG, f"{a.csv}: not a floors CSV (needs columns {', '.join(need)})")
    out = []
    out.append("| floor | body | amplitude scale (foot 0 / 1, um) | class "
               "| duty cycle foot 0 / foot 1 (trailing / leading) % | mean force in contact foot 0 / 1 N "
               "| time-mean force foot 0 / 1 N | peak force foot 0 / 1 N "
               "| thesis FEA duty % (Table 3) | thesis FEA force N | thesis measured duty % (Table 4) |")
    out.append("|" + "---|" * 11)
    for r in rows:
        fl = r["floor.material"]
        body = "heave + pitch" if r["model.pitch"] == "true" else "heave only"
        s = num(r, "drive.amplitude_scale")
        amp = f"{s:g} ({NOMINAL_FOOT_AMPLITUDE_UM[0] * s:.2f} / {NOMINAL_FOOT_AMPLITUDE_UM[1] * s:.2f})"
        if r["class"] == "failed":
            out.append(f"| {fl} | {body} | {amp} | failed | | | | | | | |")
            continue
        cf = [num(r, f"contact_fraction_{i}") for i in (0, 1)]
        fm = [num(r, f"contact_force_mean_n_{i}") for i in (0, 1)]
        fp = [num(r, f"contact_force_peak_n_{i}") for i in (0, 1)]
        fc = [fm[i] / cf[i] if cf[i] > 0 else float("nan") for i in (0, 1)]
        fea = FEA.get(fl)
        meas = MEASURED.get(fl)
        out.append(
            f"| {fl} | {body} | {amp} | {cls(r)} | {100 * cf[0]:.1f} / {100 * cf[1]:.1f} "
            f"| {fc[0]:.3f} / {fc[1]:.3f} | {fm[0]:.4f} / {fm[1]:.4f} | {fp[0]:.3g} / {fp[1]:.3g} "
            + (f"| {fea[0][0]} / {fea[0][1]} | {fea[1][0]} / {fea[1][1]} " if fea else "| | ")
            + (f"| {meas[0]} / {meas[1]} |" if meas else "| |"))
    text = "\n".join(out) + "\n"
    rd.write_text(a.out, text)
    return 0

