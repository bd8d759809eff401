"""Check that the numbers README.md, results/ and docs/ quote are the shipped results'.

    tools/plot check-readme-numbers [--root DIR] [--verbose]     (numpy; CTest: readme_numbers)

Every check recomputes one quoted figure from results/ (the sweep CSVs, the nominal
runs' summary.csv, the compliant floors CSV, results/speed/, results/friction/, the
plane-stress check, timings.txt, the commands of tools/results.sh; the analytic beam from
its closed form) and asks that the file quote it in exactly the words of its template,
the number formatted as the file prints it: README.md (the answer in five lines),
results/README.md (the answer in full, the maps, the beam, the compliant floors),
results/speed/ and results/friction/ (their tables), docs/limits.md and docs/usage.md.
Every table row with a number in README.md, results/README.md, results/speed/README.md
and results/friction/README.md must be one a check quoted (no table left out), and every
relative Markdown link in README.md, docs/*.md and results/**/*.md must name an existing
file (and heading, for a #anchor). The files wrap lines, so both sides are compared with
runs of white space collapsed to one space. A failure names the file, the expected text,
and what the file says there instead when a template with the number left open matches.
Exit 0: all quoted; 1: some differ; 2: a file is missing or malformed; 77 (CTest:
skipped) from tools/plot when no Python has numpy.
"""
import argparse
import math
import json
import os
import re
import statistics
import sys

import numpy as np

from . import readers as rd
from . import friction_tables
from . import speed_table
from . import tolerance_summary as tol
from .gallop import ROOT

PROG = "tools/plot check-readme-numbers"

# Where the quoted numbers live: the README's five lines and results/README.md's answer in
# full quote the same figures; the parts' tables sit in their folders' READMEs.
ANSWER = ("README.md", "results/README.md")
SPEED = "results/speed/README.md"
FRICTION = "results/friction/README.md"
# Files whose every table row with a number must be one a check quoted (none left out).
TABLE_FILES = ("README.md", "results/README.md", SPEED, FRICTION, "results/device/README.md")

# Nodes of bending mode 1 of the nominal stator (gallop modes: a uniform free-free beam,
# 0.2241575 L and 0.7758425 L of L = 28 mm); a foot between them is "inner".
NODES_M = (0.028 * 0.2241575, 0.028 * 0.7758425)


class Checker:
    def __init__(self, root, verbose):
        self.root = root
        self.verbose = verbose
        self.texts = {}
        self.failures = []
        self.count = 0
        self.matched = {}  # rel -> the quoted texts found in it (for the tables' coverage)

    def text(self, rel):
        if rel not in self.texts:
            with open(os.path.join(self.root, rel), encoding="utf-8") as f:
                # shell line continuations and line wraps read as one space
                self.texts[rel] = re.sub(r"\s+", " ", f.read().replace("\\\n", " "))
        return self.texts[rel]

    def quoted(self, rel, template, *values, why=""):
        """`template` with each {} replaced by the matching value must be in file `rel`."""
        self.count += 1
        expected = re.sub(r"\s+", " ", template.format(*values))
        body = self.text(rel)
        if expected in body:
            self.matched.setdefault(rel, []).append(expected)
            if self.verbose:
                print(f"ok   {rel}: {expected}")
            return
        # What the file says instead: the template with the numbers left open.
        parts = [re.escape(p) for p in re.sub(r"\s+", " ", template).split("{}")]
        pattern = r"([-+0-9.e]+)".join(parts)
        m = re.search(pattern, body) if len(template.replace("{}", "").strip()) >= 3 else None
        instead = f"; it says '{m.group(0)}'" if m else "; no text of that form found"
        self.failures.append(f"{rel}: expected '{expected}'{instead}" + (f" ({why})" if why else ""))
        if self.verbose:
            print(f"FAIL {self.failures[-1]}")


def load_sweep(root, rel):
    """A sweep CSV as a dict of numpy columns (strings for class, floats elsewhere)."""
    rows = rd.read_sweep(os.path.join(root, rel))[2]
    if not rows:
        raise ValueError(f"{rel}: no rows")
    return rd.columns(rows)


def pct(x, digits=1):
    return f"{100 * x:.{digits}f}"


def share(mask, sel):
    n = int(np.count_nonzero(sel))
    return np.count_nonzero(mask & sel) / n if n else float("nan")


def check_quickstart(c, root):
    """The main job: the device map's size and time."""
    q = load_sweep(root, "results/quickstart.csv")
    cls = q["class"]
    c.quoted("README.md", "({} points, about {} s on 2 cores", len(cls), timing(root, "quickstart")[0],
             why="results/timings.txt, wall time rounded to 10 s")
    if np.any(cls == "periodic"):
        c.failures.append("README.md: says no quickstart point is periodic; results/quickstart.csv has some")
    c.quoted("README.md", "no point gallops periodically: {} % chaotic, {} % quasiperiodic,\n   and {} % never leave the floor",
             f"{100 * np.mean(cls == 'chaotic'):.0f}", f"{100 * np.mean(cls == 'quasiperiodic'):.0f}",
             f"{100 * np.mean(cls == 'permanent_contact'):.0f}")
    contact = cls == "permanent_contact"
    floquet = q["floquet_modulus_max"][contact]
    c.quoted("README.md", "(`permanent_contact`, up to {} V: the body rides its contacts, vertically periodic at the "
             "drive period with Floquet moduli {}-{}, and slides forward at up to {} m/s)",
             f"{q['drive.voltage'][contact].max():.0f}", f"{floquet.min():.3f}", f"{floquet.max():.3f}",
             f"{q['speed_m_s'][contact].max():.2f}")
    # The census at the device (results/device/commands.sh): one chaotic attractor per floor.
    speeds = []
    for floor in ("delrin", "nylon", "plexiglas"):
        with open(os.path.join(root, f"results/device/basins_{floor}.json")) as f:
            census = json.load(f)
        attractors = census["attractors"]
        if len(attractors) != 1 or attractors[0]["class"] != "chaotic" or census["states"] != 64:
            c.failures.append(f"results/device/basins_{floor}.json: not one chaotic attractor of 64 releases")
        a = attractors[0]
        speeds.append(f"{a['speed_m_s']:.3f}")
        name, mu, measured = {"delrin": ("Delrin", "0.25", "0.048"), "nylon": ("Nylon", "0.30", "0.067"),
                              "plexiglas": ("Plexiglas", "0.50", "0.110")}[floor]
        c.quoted("results/device/README.md", "| {} | {} | 64 | chaotic | {} | {} - {} | {} | {} |", name, mu,
                 speeds[-1], f"{a['speed_min_m_s']:.3f}", f"{a['speed_max_m_s']:.3f}", f"{a['lyapunov']:.3f}",
                 measured)
    c.quoted("README.md", "floors, at {} / {} / {} m/s on Delrin / Nylon / Plexiglas", *speeds)


def check_thesis_model(c, root):
    """The Paper I map (studies/thesis_model.toml): the answer's numbers."""
    q = load_sweep(root, "results/thesis_model.csv")
    g, cls = q["gamma_0"], q["class"]
    per, cha = cls == "periodic", cls == "chaotic"
    above10 = share(per, g >= 10)
    top = float(np.max(g[per]))
    for rel in ANSWER:
        c.quoted(rel, "foot Gamma below 1.5 is periodic at {} % of the points", f"{100 * share(per, g < 1.5):.0f}")
        c.quoted(rel, "above 10 at {} 1 %", "under" if above10 < 0.01 else "over")
        c.quoted(rel, "above {} never", f"{math.ceil(top)}", why=f"largest periodic Gamma_0 {top:.3f}")
    c.quoted("results/README.md", "No point above Gamma {} is periodic", f"{math.ceil(top)}")
    c.quoted("results/README.md", "{}% of the points are periodic, {}% chaotic, {}% unsettled",
             pct(per.mean()), pct(cha.mean()), pct((cls == "unsettled").mean()))
    bands = [("< 1", 0, 1), ("1 - 1.5", 1, 1.5), ("1.5 - 3", 1.5, 3), ("3 - 10", 3, 10), ("10 - 100", 10, 100)]
    for label, lo, hi in bands:
        sel = (g >= lo) & (g < hi)
        c.quoted("results/README.md", f"| {label} | {{}} | {{}}% | {{}}% |", int(sel.sum()), pct(share(per, sel)),
                 pct(share(cha, sel)))
    sel = g >= 100
    c.quoted("results/README.md", "| >= 100 | {} | {} | {}% |", int(sel.sum()),
             "0" if share(per, sel) == 0 else pct(share(per, sel)) + "%", f"{100 * share(cha, sel):g}")
    pk = lambda p, k: per & (q["period"] == p) & (q["cycles"] == k)  # noqa: E731
    c.quoted("results/README.md", "(2/1, {}% of the map) or 1/1 ({}%)", pct(pk(2, 1).mean()), pct(pk(1, 1).mean()))
    nominal = (q["drive.voltage"] == 30) & (np.abs(q["contact.restitution"] - 0.6) < 1e-12)
    c.quoted("results/README.md", "At the nominal point the impact map's Lyapunov exponent is {} per impact",
             f"{float(q['lyapunov'][nominal][0]):.1f}")
    for e in (0.4, 0.6):
        sel = np.abs(q["contact.restitution"] - e) < 1e-9
        onset = float(np.min(g[sel & cha]))
        g1 = math.pi * (1 - e) / (1 + e)
        pd = math.sqrt(g1 ** 2 + (2 * (1 + e * e) / (1 + e) ** 2) ** 2)
        c.quoted("results/README.md", f"{{}} against {{}} for e = {e}", f"{onset:.2f}", f"{pd:.2f}")


def check_pitch(c, root):
    q = load_sweep(root, "results/quickstart_pitch.csv")
    g, cls, e = q["gamma_0"], q["class"], q["contact.restitution"]
    oom = cls == "out_of_model"
    c.quoted("docs/limits.md", "on the quickstart_pitch map {} % of the points", pct(oom.mean()))
    shares = [(k, (cls == k).mean()) for k in ("chaotic", "resting", "periodic", "quasiperiodic", "unsettled")]
    c.quoted("results/README.md", "19.9% of the points are out_of_model ({}), " + ", ".join(f"{{}}% {k}" for k, _ in shares),
             int(oom.sum()), *[pct(s) for _, s in shares])
    lo_e, hi_e = float(np.min(g[oom & (np.abs(e - 0.1) < 1e-9)])), float(np.min(g[oom & (np.abs(e - 0.9) < 1e-9)]))
    c.quoted("docs/limits.md", "foot Gamma ~{} at e = 0.9 to ~{} at e = 0.1", f"{round(hi_e, -1):.0f}", f"{round(lo_e, -1):.0f}")
    c.quoted("results/README.md", "foot Gamma_0 ~ {} ({} V) at e = 0.1 to ~ {} ({} V) at e = 0.9",
             f"{round(lo_e, -1):.0f}", f"{float(np.min(q['drive.voltage'][oom & (np.abs(e - 0.1) < 1e-9)])):.1f}",
             f"{round(hi_e, -1):.0f}", f"{float(np.min(q['drive.voltage'][oom & (np.abs(e - 0.9) < 1e-9)])):.2f}")
    c.quoted("results/README.md", "none below Gamma_0 = {}, {}% of the points for 100 <= Gamma_0 < 1000, {}% at Gamma_0 >= 1000",
             f"{math.floor(float(np.min(g[oom])) / 10) * 10}", pct(share(oom, (g >= 100) & (g < 1000))),
             pct(share(oom, g >= 1000)))
    c.quoted("results/README.md", "where the rest ({}%) is chaotic", pct(share(cls == "chaotic", g >= 1000)))
    c.quoted("results/README.md", "{} of the out_of_model points passed the bound only in the transient",
             int(np.count_nonzero(oom & (q["max_pitch_rad"] <= 0.1))))
    per = cls == "periodic"
    c.quoted("results/README.md", "the largest pitch of any periodic run is {} rad",
             f"{float(np.max(q['max_pitch_run_rad'][per])):.3f}")
    below1 = g < 1
    c.quoted("results/README.md", "({}% resting, {}% periodic)", pct(share(cls == "resting", below1)), pct(share(per, below1)))
    bands = [(1, 1.5), (1.5, 3), (3, 10), (10, 100), (100, 1000)]
    vals = [pct(share(per, (g >= lo) & (g < hi))) for lo, hi in bands]
    c.quoted("results/README.md", "{}% for 1 <= Gamma_0 < 1.5, {}% for 1.5-3, {}% for 3-10, {}% for 10-100, {}% for 100-1000",
             *vals)
    c.quoted("results/README.md", "(scattered points up to Gamma_0 = {})", f"{float(np.max(g[per])):.0f}")
    within = ~oom
    c.quoted("results/README.md", "Among the points that stay within the bound, {}% are chaotic, {}% resting and {}% periodic",
             pct(share(cls == "chaotic", within)), pct(share(cls == "resting", within)), pct(share(per, within)))


def quadrant(cols):
    f_in = (cols["feet.positions[0]"] > NODES_M[0]) & (cols["feet.positions[0]"] < NODES_M[1])
    r_in = (cols["feet.positions[1]"] > NODES_M[0]) & (cols["feet.positions[1]"] < NODES_M[1])
    return f_in & r_in, ~f_in & ~r_in, f_in != r_in


def check_feet(c, root):
    q = load_sweep(root, "results/feet_nominal.csv")
    cls = q["class"]
    per, uns, cha = cls == "periodic", cls == "unsettled", cls == "chaotic"
    c.quoted("results/README.md", "At 30 V (2809 points: {}% chaotic, {}% unsettled, {}% periodic)",
             pct(cha.mean()), pct(uns.mean()), pct(per.mean()))
    inner, outer, anti = quadrant(q)
    c.quoted("results/README.md", "is chaotic: {} of {} points", int(np.count_nonzero(anti & cha)), int(anti.sum()))
    for name, sel in (("inner/inner", inner), ("outer/outer", outer)):
        c.quoted("results/README.md", f"{name} {{}}% periodic, {{}}% unsettled, {{}}% chaotic ({{}} points)",
                 pct(share(per, sel)), pct(share(uns, sel)), pct(share(cha, sel)), int(sel.sum()))
    P, K = q["period"][per], q["cycles"][per]
    med = statistics.median(K.tolist())
    c.quoted("results/README.md", "P = {}-{} impacts over K = {} to {} drive periods (median {}",
             int(P.min()), int(P.max()), int(K.min()), f"{K.max():.1e}".replace("e+0", "e").replace("e+", "e"),
             f"{med:.1e}".replace("e+0", "e").replace("e+", "e"))
    c.quoted("results/README.md", "(median largest height {} m)", f"{statistics.median(q['max_height_m'].tolist()):.1f}")

    q = load_sweep(root, "results/feet_low_drive.csv")
    cls = q["class"]
    per, uns, cha = cls == "periodic", cls == "unsettled", cls == "chaotic"
    c.quoted("results/README.md", "{}% chaotic, {}% unsettled, {}% periodic, {}% resting) periodic motion appears",
             pct(cha.mean()), pct(uns.mean()), pct(per.mean()), pct((cls == "resting").mean()))
    inner, outer, anti = quadrant(q)
    c.quoted("results/README.md", "mostly unsettled (inner/inner {}%, outer/outer {}%) with about a quarter periodic ({}%, {}%)",
             pct(share(uns, inner)), pct(share(uns, outer)), pct(share(per, inner)), pct(share(per, outer)))
    fi = q["feet.positions[0]"] > NODES_M[0]
    anti_shares = [share(per, anti & fi), share(per, anti & ~fi)]
    c.quoted("results/README.md", "the antiphase quadrants are {}% chaotic and {}-{}% periodic",
             f"{100 * share(cha, anti):.0f}", f"{100 * min(anti_shares):.0f}", f"{100 * max(anti_shares):.0f}")


def check_stator(c, root):
    q = load_sweep(root, "results/stator_length.csv")
    g, cls = q["gamma_0"], q["class"]
    per = cls == "periodic"
    c.quoted("results/README.md", "{}% periodic, {}% chaotic, {}% unsettled. The periodic region",
             pct(per.mean()), pct((cls == "chaotic").mean()), pct((cls == "unsettled").mean()))
    perv = {L: float(np.median(g[np.abs(q["stator.length"] - L) < 1e-9] / q["drive.voltage"][np.abs(q["stator.length"] - L) < 1e-9]))
            for L in (0.020, 0.028, 0.040)}
    c.quoted("results/README.md", "({}/V at 20 mm, {}/V at 28 mm, {}/V at 40 mm)",
             f"{perv[0.020]:.0f}", f"{perv[0.028]:.0f}", f"{perv[0.040]:.0f}")
    b = [share(per, sel) for sel in (g < 1, (g >= 1) & (g < 1.5), (g >= 1.5) & (g < 3), (g >= 3) & (g < 10),
                                     (g >= 10) & (g < 100))]
    c.quoted("results/README.md", "{}% of the points with Gamma_0 < 1 and {}% with 1 <= Gamma_0 < 1.5 are periodic, {}% "
             "between 1.5 and 3, {}% between 3 and 10, {}% between 10 and 100", *[pct(x) for x in b])
    c.quoted("results/README.md", "(largest periodic Gamma_0: {})", f"{float(np.max(g[per])):.1f}")


def check_table(c, root):
    q = load_sweep(root, "results/table_limit.csv")
    g, e, cls = q["table.gamma"], q["contact.restitution"], q["class"]
    per = cls == "periodic"
    shares = [pct((cls == k).mean()) for k in ("periodic", "unsettled", "chaotic", "resting")]
    c.quoted("results/README.md", "{} points: {}% periodic, {}% unsettled, {}% chaotic, {}% resting", len(cls), *shares)
    inside, total, window, reached = [], [], [], []
    for n in range(1, 5):
        gn = n * math.pi * (1 - e) / (1 + e)
        gpd = np.sqrt(gn ** 2 + (2 * (1 + e ** 2) / (1 + e) ** 2) ** 2)
        win = (g >= gn) & (g <= gpd)
        orbit = per & (q["period"] == 1) & (q["cycles"] == n)
        inside.append(int(np.count_nonzero(orbit & win)))
        total.append(int(orbit.sum()))
        window.append(int(win.sum()))
        reached.append(np.count_nonzero(orbit & win) / win.sum())
    c.quoted("results/README.md", "(n = 1: {} of {}; n = 2: {} of {}; n = 3: {} of {}; n = 4: {} of {})",
             *[x for pair in zip(inside, total) for x in pair])
    c.quoted("results/README.md", "the period-doubled orbit 2/2 takes over ({}% of the map)",
             pct((per & (q["period"] == 2) & (q["cycles"] == 2)).mean()))
    c.quoted("results/README.md", "{}% of the n = 1 window's {} points, {}% of n = 2 ({}), {}% of n = 3 ({}), {}% of n = 4 ({})",
             *[x for pair in zip([f"{100 * r:.0f}" for r in reached], window) for x in pair])
    above = g > 1
    low, high, mid = above & (e < 0.5), above & (e >= 0.75), above & (e >= 0.5) & (e < 0.75)
    cols = [share(per, low & (g == v)) for v in np.unique(g[above])]
    c.quoted("results/README.md", "for e < 0.5, {}% of the points above Gamma 1 are periodic ({}-{}% at each Gamma from {} to {})",
             pct(share(per, low)), f"{100 * min(cols):.0f}", f"{100 * max(cols):.0f}", f"{float(np.min(g[above])):g}",
             f"{float(np.max(g)):g}")
    c.quoted("results/README.md", "For e >= 0.75 the map above Gamma 1 is {}% chaotic and {}% unsettled; in between "
             "(0.5-0.75) unsettled ({}%) and periodic ({}%) share it", pct(share(cls == "chaotic", high)),
             pct(share(cls == "unsettled", high)), pct(share(cls == "unsettled", mid)), pct(share(per, mid)))


def check_nominal(c, root):
    rows = {r["run"]: r for r in rd.read_table(os.path.join(root, "results/nominal/summary.csv"))[2]}
    lyap = [float(rows[f"heave_e{e}"]["lyapunov_per_impact"]) for e in ("0.3", "0.6", "0.9")]
    pitch = [float(rows[f"pitch_e{e}"]["max_pitch_run_rad"]) for e in ("0.3", "0.6", "0.9")]
    for rel in ANSWER:
        c.quoted(rel, "exponent of {} to {} per impact", f"{min(lyap):.1f}", f"{max(lyap):.1f}")
        c.quoted(rel, "small-angle model, {} to {} rad", f"{pitch[0]:.1f}", f"{pitch[2]:.0f}")
    c.quoted("results/README.md", "its pitch reaches {}, {} and {} rad", f"{pitch[0]:.1f}", f"{pitch[1]:.1f}", f"{pitch[2]:.0f}")


def check_compliant(c, root):
    q = load_sweep(root, "results/compliant/floors.csv")
    at1 = q["drive.amplitude_scale"] == 1
    heave, pitch = q["model.pitch"] == "false", q["model.pitch"] == "true"
    lyap = []
    for floor, name in (("delrin", "Delrin"), ("nylon", "Nylon"), ("plexiglas", "Plexiglas")):
        fl = q["floor.material"] == floor
        h = np.flatnonzero(fl & at1 & heave)[0]
        p = np.flatnonzero(fl & at1 & pitch)[0]
        cf = lambda i, k: 100 * q[f"contact_fraction_{k}"][i]  # noqa: E731
        force = lambda i, k: q[f"contact_force_mean_n_{k}"][i] / q[f"contact_fraction_{k}"][i]  # noqa: E731
        c.quoted("results/README.md", f"| {name} | {{}} | {{}} | {{}} | {{}} / {{}} | {{}} / {{}} | {{}} / {{}} | {{}} / {{}} |",
                 *README_THESIS[floor], f"{cf(h, 0):.1f}", f"{cf(h, 1):.1f}", f"{force(h, 0):.2f}", f"{force(h, 1):.2f}",
                 f"{cf(p, 0):.1f}", f"{cf(p, 1):.1f}", q["class"][h], q["class"][p])
        lyap.append(q["lyapunov"][h])
    lo, hi = f"{min(lyap):.2f}", f"{max(lyap):.2f}"
    c.quoted("results/README.md", "every floor is chaotic, with {} per contact", lo if lo == hi else f"{lo}-{hi}")
    i = np.flatnonzero(at1 & heave)
    weight = q["contact_force_mean_n_0"][i] + q["contact_force_mean_n_1"][i]
    c.quoted("results/README.md", "The feet carry the weight on average ({} N)", f"{float(np.mean(weight)):.3f}")


def check_speed(c, root):
    """results/speed/README.md's tables: every row is speed-table's."""
    folder = os.path.join(root, "results/speed")
    data = speed_table.load(folder)
    for row in speed_table.forward_rows(data):
        c.quoted(SPEED, "{}", row, why="tools/plot speed-table results/speed (forward table)")
    _, _, doubled = rd.read_table(os.path.join(folder, "doubled.csv"))
    shifts = [z for _, _, z in speed_table.doubled_shifts(data, doubled) if not math.isnan(z)]
    c.quoted(SPEED, "moves no bouncing run's speed by more than {} combined standard errors",
             f"{max(shifts):.1f}")
    _, _, reverse = rd.read_table(os.path.join(folder, "reverse.csv"))
    for row in speed_table.reverse_table(reverse)[5:]:
        c.quoted(SPEED, "{}", row, why="tools/plot speed-table results/speed (reverse table)")


# The thesis' columns of the README's floors table (Paper II, Tables 3 and 4), as quoted.
README_THESIS = {"delrin": ("15 / 30", "0.8 / 0.5", "32 / 51"), "nylon": ("18 / 33", "1.2 / 0.8", "32 / 51"),
                 "plexiglas": ("30 / 60", "2.7 / 1.1", "32 / 51")}


def timing(root, study):
    """(wall rounded to 10 s, cpu rounded to 1 s) of a study in results/timings.txt."""
    with open(os.path.join(root, "results/timings.txt")) as f:
        for line in f:
            m = re.match(rf"{re.escape(study)}\s+wall\s+([0-9.]+) s\s+cpu\s+([0-9.]+) s", line)
            if m:
                return f"{round(float(m.group(1)), -1):.0f}", f"{float(m.group(2)):.0f}"
    raise ValueError(f"results/timings.txt: no line for {study}")


def check_timings(c, root):
    cpu = {s: timing(root, s)[1] for s in ("thesis_model", "quickstart_pitch", "feet_nominal", "feet_low_drive",
                                           "stator_length", "table_limit")}
    c.quoted("results/README.md", "7865 points, {} CPU-s, about {} s on 2 cores)", cpu["thesis_model"],
             timing(root, "thesis_model")[0])
    c.quoted("results/README.md", "(the same 7865-point grid with `model.pitch = true`; {} CPU-s)", cpu["quickstart_pitch"])
    c.quoted("results/README.md", "(2809 points each, {} and {} CPU-s)", cpu["feet_nominal"], cpu["feet_low_drive"])
    c.quoted("results/README.md", "(3321 points, {} CPU-s)", cpu["stator_length"])
    c.quoted("results/README.md", "(26016 points, {} CPU-s)", cpu["table_limit"])
    walls, cpus = 0.0, 0.0
    with open(os.path.join(root, "results/timings.txt")) as f:
        for line in f:
            m = re.match(r"\S+\s+wall\s+([0-9.]+) s\s+cpu\s+([0-9.]+) s", line)
            if m:
                walls += float(m.group(1))
                cpus += float(m.group(2))
    c.quoted("results/README.md", "About {} CPU-minutes in all (about {} minutes on 2 cores;", f"{cpus / 60:.0f}",
             f"{walls / 60:.1f}")
    c.quoted("README.md", "regenerated by `tools/results.sh studies` (about {} minutes on 2 cores)", f"{walls / 60:.1f}")


def check_commands(c, root):
    """The README's commands are the ones that drew the shipped figures."""
    with open(os.path.join(root, "tools/results.sh")) as f:
        script = f.read()
    title = re.search(r'^\s*quickstart\) echo "([^-"][^"]*)" ;;', script, re.M).group(1)
    marks = re.search(r'^\s*quickstart\) echo "(--[^"]*)" ;;', script, re.M).group(1)
    c.quoted("README.md", 'tools/plot map studies/quickstart.csv --out map.png {} --title "{}"', marks, title,
             why="tools/results.sh studies draws results/quickstart.png so")
    orbit = re.search(r'"\$gallop" orbit (.*?) --out "\$orbit.csv"', script, re.S).group(1)
    orbit = re.sub(r"\s*\\\n\s*", " ", orbit)
    c.quoted("docs/usage.md", "build/gallop orbit {} --out orbit.csv", orbit, why="tools/results.sh studies' orbit run")
    c.quoted("results/README.md", "gallop orbit {} --out results/orbit_table_e0.5.csv", orbit)


def check_pitch_speeds(c, root):
    """results/friction/README.md's "With pitch" table: every row of results/friction/pitch_speeds.md
    (made by tools/plot friction-tables) verbatim."""
    with open(os.path.join(root, "results", "friction", "pitch_speeds.md"), encoding="utf-8") as f:
        rows = [line.strip() for line in f if line.startswith("| ") and "V |" in line]
    if not rows:
        raise ValueError("results/friction/pitch_speeds.md has no table rows")
    for row in rows:
        c.quoted(FRICTION, row.replace("{", "{{").replace("}", "}}"), why="results/friction/pitch_speeds.md")


# Roots of cos(x) cosh(x) = 1, the free-free beam's beta_n L (n = 1..7).
def free_free_roots(count):
    roots, k = [], 1
    while len(roots) < count:
        lo, hi = (k + 0.5) * math.pi - 0.5, (k + 0.5) * math.pi + 0.5
        f = lambda x: math.cos(x) * math.cosh(x) - 1  # noqa: E731
        for _ in range(200):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if f(lo) * f(mid) > 0 else (lo, mid)
        roots.append(0.5 * (lo + hi))
        k += 1
    return roots


# The nominal stator as results/README.md's beam section quotes it (docs/model.md s.2):
# steel, E = 170 GPa, rho = 7850 kg/m^3, L = 28 mm, h = 5 mm; the analytic column is the
# uniform Euler-Bernoulli beam's closed form f_n = (beta_n L)^2 / (2 pi L^2) sqrt(E h^2 / (12 rho)).
NOMINAL_BEAM = {"E": 170e9, "rho": 7850.0, "L": 0.028, "h": 0.005}


def check_beam(c, root):
    """results/README.md's beam table: the analytic column from the closed form (its mode 1
    also results/thesis/README.md's, which CTest thesis_table keeps in step with gallop), the
    FE frame's frequencies and kinds and the thesis' FEA from results/plane_stress_check.md's
    result table, FE vs FEA recomputed, the measured drives from results/thesis/README.md."""
    b = NOMINAL_BEAM
    scale = math.sqrt(b["E"] * b["h"] ** 2 / (12 * b["rho"])) / (2 * math.pi * b["L"] ** 2)
    analytic = [x * x * scale / 1e3 for x in free_free_roots(7)]
    with open(os.path.join(root, "results/plane_stress_check.md"), encoding="utf-8") as f:
        text = f.read()
    rows = re.findall(r"^\| (\d) \| [0-9.]+ \| [^|]+ \| ([0-9.]+) \((\w+)\) \| ([0-9.]+) \|", text, re.M)
    if len(rows) != 7:
        raise ValueError(f"results/plane_stress_check.md: {len(rows)} rows in its result table, expected 7")
    with open(os.path.join(root, "results/thesis/README.md"), encoding="utf-8") as f:
        thesis = f.read()
    fwd = re.search(r"^\| forward drive: first bending mode, analytic beam \| kHz \| ([0-9.]+) \| [0-9.]+ "
                    r"\| ([0-9.]+) \|", thesis, re.M)
    rev = re.search(r"^\| reverse drive: first extensional mode, FE frame \| kHz \| ([0-9.]+) \|", thesis, re.M)
    if not fwd or not rev:
        raise ValueError("results/thesis/README.md: no forward / reverse drive frequency rows")
    c.quoted("results/thesis/README.md", "| forward drive: first bending mode, analytic beam | kHz | {} | 29.11 | {} |",
             fwd.group(1), f"{analytic[0]:.3f}", why="the closed-form first mode")
    measured = {"1": f"{fwd.group(1)} (forward drive)", "3": f"{rev.group(1)} (reverse drive)"}
    for (n, frame, kind, fea), eb in zip(rows, analytic):
        dev = 100 * (float(frame) / float(fea) - 1)
        c.quoted("results/README.md", "| {} | {} | {} | {} | {} | {} % | {} |", n, f"{eb:.3f}", frame, kind, fea,
                 f"{dev:+.1f}", measured.get(n, ""), why="closed form, plane_stress_check.md, thesis/README.md")


def check_thesis_speeds(c, root):
    """results/friction/README.md's "Against the thesis" table and its pitch sentence, from
    results/friction/thesis_tables.csv (the runs of tools/plot friction-tables)."""
    _, _, rows = rd.read_table(os.path.join(root, "results/friction/thesis_tables.csv"))

    def forward(contact, floor):
        sel = [r for r in rows if r["case"] == "forward" and r["beam"] == "analytic" and r["contact"] == contact
               and r["amplitude"] == "calibrated" and r["floor"] == floor]
        if len(sel) != 3:
            raise ValueError(f"results/friction/thesis_tables.csv: {len(sel)} {contact} rows on {floor}, expected 3")
        return sel

    speeds = lambda sel: " / ".join(f"{float(r['speed']):.3f}" for r in sel)  # noqa: E731
    def duty(sel):
        return "/".join(f"{100 * float(r[f'contact_{k}']):.0f}" for r in sel if r["restitution"] == "0.6"
                        for k in (0, 1))
    pitch = []
    for floor, mu, fea, fea_duty, measured in friction_tables.FLOORS:
        rig, com = forward("rigid", floor), forward("compliant", floor)
        name = floor.capitalize()
        c.quoted(FRICTION, "| {} ({}) | {} | {} | {} | {} | {}; {}; {}; {} |", name, f"{mu:.2f}", fea, measured,
                 speeds(rig), speeds(com), fea_duty.replace("% ", "").replace("%", "").replace(" ", ""), "32/51",
                 duty(rig), duty(com), why="results/friction/thesis_tables.csv")
        pitch.append(f"{speeds(forward('rigid_pitch', floor))} ({name})")
    c.quoted(FRICTION, "the calibrated speeds are {}, {}, {}:", *pitch)


def check_tables_covered(c, root):
    """Every table row with a number in TABLE_FILES is a row some check quoted: no table is
    left out of the check (header and separator rows excepted, and tables listing files,
    whose header starts `| file |`)."""
    for rel in TABLE_FILES:
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            lines = f.read().splitlines()
        quoted = c.matched.get(rel, [])
        header = ""
        for i, line in enumerate(lines):
            row = re.sub(r"\s+", " ", line.strip())
            if not row.startswith("|"):
                header = ""
                continue
            if i + 1 < len(lines) and re.fullmatch(r"\|[|:\- ]+", lines[i + 1].strip()):
                header = row  # a header row
                continue
            if header.startswith("| file |") or not re.search(r"\d", row) or re.fullmatch(r"[|:\- ]+", row):
                continue
            c.count += 1
            if not any(row in q for q in quoted):
                c.failures.append(f"{rel}:{i + 1}: table row not checked by any quoted number: '{row[:80]}'")


def heading_anchors(text):
    """GitHub's anchors of a Markdown file's headings (lower case, punctuation dropped,
    spaces to hyphens, -1, -2 for repeats)."""
    anchors, seen = set(), {}
    fence = False
    for line in text.splitlines():
        if line.startswith("```"):
            fence = not fence
        m = None if fence else re.match(r"#{1,6} (.*)", line)
        if m:
            slug = re.sub(r"[^\w\- ]", "", m.group(1).strip().lower()).replace(" ", "-")
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            anchors.add(slug if n == 0 else f"{slug}-{n}")
    return anchors


def markdown_files(root):
    files = ["README.md"] + sorted(os.path.join("docs", f) for f in os.listdir(os.path.join(root, "docs"))
                                   if f.endswith(".md"))
    for folder, _, names in sorted(os.walk(os.path.join(root, "results"))):
        files += sorted(os.path.relpath(os.path.join(folder, n), root) for n in names if n.endswith(".md"))
    return files


def check_links(c, root):
    """Every relative Markdown link in README.md, docs/*.md and results/**/*.md names an
    existing file, and its #anchor (if any) a heading of that file."""
    for rel in markdown_files(root):
        with open(os.path.join(root, rel), encoding="utf-8") as f:
            text = f.read()
        body = re.sub(r"```.*?```", "", text, flags=re.S)
        for target in re.findall(r"\]\(([^)\s]+)\)", body):
            if re.match(r"[a-z]+:", target):
                continue
            c.count += 1
            path, _, anchor = target.partition("#")
            full = os.path.normpath(os.path.join(root, os.path.dirname(rel), path)) if path else os.path.join(root, rel)
            if not os.path.exists(full):
                c.failures.append(f"{rel}: link '{target}': no such file")
                continue
            if anchor and full.endswith(".md"):
                with open(full, encoding="utf-8") as f:
                    if anchor not in heading_anchors(f.read()):
                        where = os.path.relpath(full, root)
                        c.failures.append(f"{rel}: link '{target}': no heading #{anchor} in {where}")


# The README is a reference (issue 28): at most this many lines, a contents list, and the
# quick start's two commands exactly as they have always been.
README_MAX_LINES = 300
QUICK_START = ("tools/setup.sh && build/gallop sweep studies/quickstart.toml    # installs, builds, runs the default study",
               "tools/setup.sh && ctest --test-dir build --output-on-failure    # installs, builds, runs the tests")


def check_readme_shape(c, root):
    with open(os.path.join(root, "README.md"), encoding="utf-8") as f:
        lines = f.read().splitlines()
    c.count += 3
    if len(lines) > README_MAX_LINES:
        c.failures.append(f"README.md: {len(lines)} lines, at most {README_MAX_LINES} (move detail to docs/, "
                          "reports to results/)")
    if "## Contents" not in lines:
        c.failures.append("README.md: no '## Contents' list")
    for command in QUICK_START:
        if command not in lines:
            c.failures.append(f"README.md: the quick start's command '{command}' is not there verbatim")


def check_tolerance(c, root):
    """results/README.md "Robust to a tolerance": speed_feet's [tolerance] columns."""
    rows = rd.read_sweep(os.path.join(root, "results/friction/speed_feet.csv"))[2]
    if not rows or "tolerance_class_kept" not in rows[0]:
        raise ValueError("results/friction/speed_feet.csv has no [tolerance] columns")
    forward = [r for r in rows if tol.number(r["speed_m_s"]) > 0]
    nominal = [r for r in rows if r["feet.positions[0]"] == "0.008" and r["feet.positions[1]"] == "0.023"]
    for row in (tol.fastest(rows, 0.2), tol.fastest(forward, 0.2), tol.fastest(rows), tol.fastest(forward),
                nominal[0] if nominal else None):
        if row is None:
            raise ValueError("results/friction/speed_feet.csv: no such placement")
        c.quoted("results/README.md", "{}", tol.placement_text(row), why="results/friction/speed_feet.csv")
    periodic = [r for r in rows if r["class"] == "periodic"]
    c.quoted("results/README.md", "{} of the {} placements are robust, and {} of the {} periodic ones",
             sum(1 for r in rows if tol.relative_range(r) <= 0.2), len(rows),
             "none" if not any(tol.relative_range(r) <= 0.2 for r in periodic) else
             sum(1 for r in periodic if tol.relative_range(r) <= 0.2), len(periodic))
    with open(os.path.join(root, "results/friction/timings.txt")) as f:
        cpu = re.search(r"^speed_feet\s+wall\s+[0-9.]+ s\s+cpu\s+([0-9.]+) s", f.read(), re.M)
    if not cpu:
        raise ValueError("results/friction/timings.txt: no line for speed_feet")
    c.quoted("results/README.md", "(6 designs per point, {} CPU-s in all;", f"{float(cpu.group(1)):.0f}")
    c.quoted("results/README.md", "(its speed moves by at least {} % within the tolerance)",
             f"{math.floor(100 * min(tol.relative_range(r) for r in periodic)):.0f}" if periodic else "0")


def main(argv):
    ap = argparse.ArgumentParser(prog=PROG, description=__doc__.split("\n\n")[0])
    ap.add_argument("--root", default=ROOT, help="the checkout whose READMEs and results/ are compared (default: this one)")
    ap.add_argument("--verbose", "-v", action="store_true", help="list every check")
    a = ap.parse_args(argv)
    c = Checker(a.root, a.verbose)
    try:
        for check in (check_quickstart, check_thesis_model, check_pitch, check_feet, check_stator, check_table, check_nominal,
                      check_compliant, check_speed, check_pitch_speeds, check_timings, check_commands, check_beam,
                      check_thesis_speeds, check_tables_covered, check_links, check_readme_shape, check_tolerance):
            check(c, a.root)
    except (OSError, ValueError, KeyError, AttributeError, IndexError, rd.InputError) as e:
        print(f"check_readme_numbers: cannot recompute ({type(e).__name__}: {e})", file=sys.stderr)
        return 2
    if c.failures:
        print(f"check_readme_numbers: {len(c.failures)} of {c.count} quoted numbers differ from results/:", file=sys.stderr)
        for f in c.failures:
            print("  " + f, file=sys.stderr)
        return 1
    print(f"check_readme_numbers: all {c.count} quoted numbers match results/")
    return 0

