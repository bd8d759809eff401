"""Markdown tables of results/speed/ beside the thesis' Paper II Tables 3 and 4.

    tools/plot speed-table results/speed --out results/speed/speed_table.md

Reads forward.csv (studies/speed_compliant.toml: heave-only, Mindlin or rigid tangential
contact), pitch_FLOOR.csv (studies/speed_compliant_pitch_FLOOR.toml: heave + pitch,
Mindlin), doubled.csv and reverse.csv (tools/plot speed-runs). Per floor and restitution:
the mean speed over the four releases, the median of their standard errors
(speed_stderr_m_s, batch means), the releases' range and their classes; then the
doubled-window check (the first release again with transient and window doubled: the
shift over the combined error) and the reverse drive. Only the standard library.
"""
import argparse
import math
import os
import statistics
import sys

from . import readers as rd

PROG = "tools/plot speed-table"

FLOORS = [("delrin", "Delrin", 0.25, "0.08", "0.048"), ("nylon", "Nylon", 0.30, "0.08", "0.067"),
          ("plexiglas", "Plexiglas", 0.50, "0.11", "0.110")]
BODIES = [("heave_mindlin", "heave, Mindlin"), ("heave_rigid", "heave, rigid tangential"),
          ("pitch_mindlin", "heave + pitch, Mindlin")]
SHORT = {"chaotic": "chaotic", "quasiperiodic": "quasiperiodic", "aperiodic": "aperiodic", "resting": "resting",
         "permanent_contact": "permanent_contact",
         "periodic": "periodic", "unsettled": "unsettled", "out_of_model": "out_of_model", "failed": "failed"}


def num(r, k):
    return rd.to_float(r.get(k, ""))


def fmt_err(x):
    return "-" if x is None or math.isnan(x) else f"{x:.1g}"


def load(folder):
    """{(floor, body, e): [row per release]} from the study CSVs."""
    out = {}

    def add(floor, body, r):
        out.setdefault((floor, body, f"{num(r, 'contact.restitution'):g}"), []).append(r)

    _, _, rows = rd.read_sweep(os.path.join(folder, "forward.csv"))
    for r in rows:
        add(r["floor.material"], "heave_" + r["contact.tangential"], r)
    for floor, *_ in FLOORS:
        _, _, rows = rd.read_sweep(os.path.join(folder, f"pitch_{floor}.csv"))
        for r in rows:
            add(floor, "pitch_mindlin", r)
    return out


def summary(rows):
    """(mean speed, median stderr, min, max, classes) over the releases."""
    v = [num(r, "speed_m_s") for r in rows]
    se = [num(r, "speed_stderr_m_s") for r in rows]
    se = [x for x in se if not math.isnan(x)]
    classes = sorted({SHORT.get(r["class"], r["class"]) for r in rows})
    return statistics.fmean(v), (statistics.median(se) if se else float("nan")), min(v), max(v), classes


def cell(rows):
    m, se, lo, hi, classes = summary(rows)
    return f"{m:.4f} +/- {fmt_err(se)} ({lo:.4f}-{hi:.4f}), {'/'.join(classes)}"


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.splitlines()[0])
    ap.add_argument("folder", help="results/speed")
    ap.add_argument("--out", help="write here instead of standard output")
    a = ap.parse_args(argv)
    try:
        data = load(a.folder)
        _, _, doubled = rd.read_table(os.path.join(a.folder, "doubled.csv"))
        _, _, reverse = rd.read_table(os.path.join(a.folder, "reverse.csv"))
    except (OSError, KeyError, rd.InputError) as e:
        rd.fail(PROG, f"{a.folder}: {e}")
    out = forward_table(data) + duty_table(data) + doubled_table(data, doubled) + reverse_table(reverse)
    text = "<!-- made by tools/plot speed-table -->\n" + "\n".join(out) + "\n"
    rd.write_text(a.out, text)
    return 0


def forward_rows(data):
    """The forward table's rows (README.md quotes them; check-readme-numbers recomputes them)."""
    rows = []
    for floor, name, mu, fea, measured in FLOORS:
        for e in ("0.3", "0.6", "0.9"):
            cells = [cell(data[(floor, b, e)]) for b, _ in BODIES]
            rows.append(f"| {name} ({mu:.2f}) | {e} | {fea} | {measured} | " + " | ".join(cells) + " | refused |")
    return rows


def forward_table(data):
    return ["Forward speed, m/s, at the LDV-calibrated amplitude (drive.amplitude_scale 0.1745, feet 0.47 / 0.43 um), "
           "compliant contact, each floor with its preset's mu; per cell: the mean over four releases (init.phase 0, "
           "pi/2, pi, 3 pi/2) +/- the median of their standard errors (batch means; - where the feet stayed down, "
           "see below), the releases' range, the classes. Heave + pitch with rigid tangential contact on a compliant "
           "floor is refused by design (the rigid-tangential compliant model is heave-only).", "",
           "| floor (mu) | e | thesis FEA (Table 3) | thesis measured (Table 4) | "
           + " | ".join(f"gallop {t}" for _, t in BODIES) + " | gallop heave + pitch, rigid tangential |",
           "|" + "---|" * 8] + forward_rows(data)


def duty_table(data):
    out = ["", "Duty cycle (contact fraction, foot 0 / foot 1 = trailing / leading, %) and slip fraction (share of "
            "contact time sliding, foot 0 / 1 %), mean over the releases; thesis: duty 32 / 51 % measured on every floor "
            "(FEA 15 / 30, 18 / 33, 30 / 60):", "",
            "| floor | e | " + " | ".join(f"{t}: duty; slip" for _, t in BODIES) + " |", "|" + "---|" * 5]
    for floor, name, *_ in FLOORS:
        for e in ("0.3", "0.6", "0.9"):
            cells = []
            for b, _ in BODIES:
                rows = data[(floor, b, e)]
                m = {k: 100 * statistics.fmean(num(r, k) for r in rows)
                     for k in ("contact_fraction_0", "contact_fraction_1", "slip_fraction_0", "slip_fraction_1")}
                cells.append(f"{m['contact_fraction_0']:.0f} / {m['contact_fraction_1']:.0f}; "
                             f"{m['slip_fraction_0']:.0f} / {m['slip_fraction_1']:.0f}")
            out.append(f"| {name} | {e} | " + " | ".join(cells) + " |")
    return out


def doubled_shifts(data, doubled):
    """[(row of doubled.csv, study's phase-0 row, shift / combined error or nan)]."""
    out = []
    for r in doubled:
        base = [x for x in data[(r["floor"], r["body"], f"{float(r['restitution']):g}")]
                if abs(num(x, "init.phase")) < 1e-12][0]
        err = math.hypot(num(base, "speed_stderr_m_s"), num(r, "stderr"))
        shift = abs(num(r, "speed") - num(base, "speed_m_s"))
        out.append((r, base, shift / err if err > 0 and not math.isnan(err) else float("nan")))
    return out


def doubled_table(data, doubled):
    out = ["", "Doubled window (tools/plot speed-runs: the first release, 40000 contacts of transient and 40000 kept, "
            "against the study's 20000 + 20000): speed, m/s, and the shift over the combined standard error:", "",
            "| floor | body | e | study (20000 + 20000) | doubled (40000 + 40000) | shift / error |", "|" + "---|" * 6]
    worst = 0.0
    for r, base, z in doubled_shifts(data, doubled):
        v0, s0, v1, s1 = num(base, "speed_m_s"), num(base, "speed_stderr_m_s"), num(r, "speed"), num(r, "stderr")
        if not math.isnan(z):
            worst = max(worst, z)
        out.append(f"| {r['floor']} | {dict(BODIES)[r['body']]} | {float(r['restitution']):g} | {v0:.4f} +/- "
                   f"{fmt_err(s0)} {base['class']} | {v1:.4f} +/- {fmt_err(s1)} {r['class']} | "
                   + ("-" if math.isnan(z) else f"{z:.1f}") + " |")
    out += ["", f"Largest shift: {worst:.1f} combined standard errors (- : feet down throughout, no batches; "
            "those runs' window is their last onset to the 100000 / 200000-period bound)."]
    return out


def reverse_table(reverse):
    out = ["", "Reverse drive (FE frame, drive.mode = 3, zeta 0.000466; the feet never leave the floor): the mean speed "
            "over [T/2, T] and [T, 2T], T = 64000 periods; thesis: -0.0007 m/s FEA (Delrin), about -0.001 measured "
            "(graphite, no preset here):", "",
            "| floor | body | e | frequency (kHz) | speed over [T/2, T] (m/s) | speed over [T, 2T] (m/s) | slip foot 0 / "
            "1 % | class |", "|" + "---|" * 8]
    for r in reverse:
        out.append(f"| {r['floor']} | {dict(BODIES)[r['body']]} | {float(r['restitution']):g} | "
                   f"{num(r, 'frequency_hz') / 1e3:.2f} | {num(r, 'speed_first'):+.5f} | {num(r, 'speed_second'):+.5f} | "
                   f"{100 * num(r, 'slip_0'):.0f} / {100 * num(r, 'slip_1'):.0f} | {r['class']} |")
    return out
