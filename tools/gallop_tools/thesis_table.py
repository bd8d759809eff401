"""Every measurement and FEA figure of the thesis beside gallop's, one table (results/thesis/).

  tools/plot thesis-table --out results/thesis/README.md [--threads 2]
  tools/plot thesis-table --fast --check results/thesis/README.md     (the CTest)

Runs `gallop modes`, `gallop calibrate` and `gallop simulate --json` ($GALLOP, else
build/gallop) and writes one Markdown table: for each quantity the thesis' measured and
FEA values (Paper II: Tables 2, 3, 4; s.7 LDV scan; s.9 reverse drive), gallop's with
compliant contact and Mindlin's tangential spring (the model that applies at the
LDV amplitude: docs/model.md, "Which contact model applies") and with the rigid floor,
gallop's error (batch-means standard error of a speed; '-' for deterministic numbers),
and gallop's value over the measured one. The design is the nominal crawler at the
LDV-calibrated amplitude (drive.amplitude_scale 0.17454867847972394, `gallop calibrate
--target feet.amplitude=0.45e-6`); nothing is tuned to the rows it is compared with
(the feet's amplitude row is the calibration target itself, marked so).

--fast computes the rows that take no simulation (frequencies, amplitudes: under a
second); --check FILE compares them with FILE's table and exits 1 on any drift.
Only the standard library.
"""
import argparse
import concurrent.futures
import os
import sys

from .gallop import PAPER1_CONFIG, require_gallop, run_json_or_exit
from . import readers as rd

PROG = "tools/plot thesis-table"
CALIBRATED = "0.17454867847972394"
FE = ["model.beam=fe", "model.modes=7"]
REVERSE = ["model.beam=fe", "drive.mode=3", "damping.zeta=0.000466"]
FLOORS = [("delrin", "Delrin", "0.25", "0.048", "0.08", ("0.8", "0.5")),
          ("nylon", "Nylon", "0.30", "0.067", "0.08", ("1.2", "0.8")),
          ("plexiglas", "Plexiglas", "0.50", "0.110", "0.11", ("2.7", "1.1"))]
FORWARD_WINDOW = ["--transient", "20000", "--impacts", "20000", "--max-periods", "100000"]
# Rigid at the LDV amplitude: flights of ~1000 drive periods (the rigid engine's cost is per
# event, so a long simulated time is cheap).
RIGID_WINDOW = ["--transient", "2000", "--impacts", "4000", "--max-periods", "100000000"]
REVERSE_T = 64000  # drive periods: the surge's mean over [T/2, T] (it settles over ~0.3 s)


def sets(pairs):
    return [a for kv in pairs for a in ("--set", kv)]


def modes(exe, extra):
    return run_json_or_exit(exe, ["modes", "--config", PAPER1_CONFIG] + sets(extra), PROG)


def fast_rows(exe):
    """Rows that need no simulation: (quantity, unit, measured, fea, compliant, rigid, error, ratio)."""
    rows = []
    analytic = modes(exe, [])["modes"]
    fe = modes(exe, FE)["modes"]
    bending = [m for m in fe if m["kind"] == "bending"]
    axial = [m for m in fe if m["kind"] == "axial"]
    f1, f1_fe, fr = analytic[0]["frequency_hz"] / 1e3, bending[0]["frequency_hz"] / 1e3, axial[0]["frequency_hz"] / 1e3
    rows.append(("forward drive: first bending mode, analytic beam", "kHz", "30.71", "29.11", f"{f1:.3f}", "(same)",
                 "-", f"{f1 / 30.71:.3f}"))
    rows.append(("forward drive: first bending mode, FE frame", "kHz", "30.71", "29.11", f"{f1_fe:.3f}", "(same)", "-",
                 f"{f1_fe / 30.71:.3f}"))
    rows.append(("reverse drive: first extensional mode, FE frame", "kHz", "89.36", "85.68", f"{fr:.3f}", "(same)", "-",
                 f"{fr / 89.36:.3f}"))
    nominal = run_json_or_exit(exe, ["calibrate", "--config", PAPER1_CONFIG, "--adjust", "drive.amplitude_scale",
                                     "--target", "feet.amplitude=0.45e-6"], PROG)
    feet = [f["amplitude_m"] * 1e6 for f in nominal["feet"]]
    um = lambda v: f"{v:.2f}"  # noqa: E731
    rows.append(("feet amplitude at 30 V, foot 0 / 1 (trailing / leading), calibrated (the calibration's target)", "um", "0.3-0.6", "-",
                 f"{um(feet[0])} / {um(feet[1])}", "(same)", "-", "target"))
    scale = float(CALIBRATED)
    rows.append(("feet amplitude at 30 V, foot 0 / 1 (trailing / leading), uncalibrated model", "um", "0.3-0.6", "-",
                 f"{um(feet[0] / scale)} / {um(feet[1] / scale)}", "(same)", "-",
                 f"{feet[0] / scale / 0.45:.1f} / {feet[1] / scale / 0.45:.1f}"))
    end, centre = nominal["end_amplitude_m"] * 1e6, nominal["centre_amplitude_m"] * 1e6
    rows.append(("stator ends' amplitude at 30 V, calibrated", "um", "about 3", "-", um(end), "(same)", "-",
                 f"{end / 3:.2f}"))
    rows.append(("stator centre's amplitude at 30 V, calibrated", "um", "0.16-0.18", "-", um(centre), "(same)", "-",
                 f"{centre / 0.17:.1f}"))
    return rows


def simulate(exe, keys, run):
    return run_json_or_exit(exe, ["simulate", "--config", PAPER1_CONFIG] + sets(keys) + run, PROG)


def device(floor, model, extra=()):
    keys = [f"drive.amplitude_scale={CALIBRATED}", "init.height=13.75e-6", f"floor.material={floor}",
            "contact.restitution=0.6"]
    keys += ["contact.model=compliant", "contact.tangential=mindlin"] if model == "compliant" else ["contact.model=rigid"]
    return keys + list(extra)


def reverse_speed(exe, floor, model):
    """The surge's mean speed over [T/2, T] from one release (its feet never leave a polymer
    floor, so there are no section points to batch), and its change to [T, 2T] (the drift left)."""
    keys = device(floor, model, REVERSE)
    if model == "rigid":  # its feet chatter: a window of impacts, batch means
        j = simulate(exe, keys, RIGID_WINDOW)
        return j["speed_m_s"], j["speed_stderr_m_s"]
    runs = [simulate(exe, keys, ["--transient", "0", "--impacts", "1000", "--max-periods", str(n)])
            for n in (REVERSE_T // 2, REVERSE_T, 2 * REVERSE_T)]
    x = [j["speed_m_s"] * j["simulated_s"] for j in runs]
    t = [j["simulated_s"] for j in runs]
    first, second = (x[1] - x[0]) / (t[1] - t[0]), (x[2] - x[1]) / (t[2] - t[1])
    return first, abs(second - first)


def num(v, spec):
    """A JSON number formatted, '-' for null (not available)."""
    return "-" if v is None else format(v, spec)


def slow_rows(exe, threads):
    jobs = {}
    with concurrent.futures.ThreadPoolExecutor(max_workers=threads) as pool:
        for model in ("compliant", "rigid"):
            window = FORWARD_WINDOW if model == "compliant" else RIGID_WINDOW
            jobs[("copper", model)] = pool.submit(simulate, exe, device("copper", model), window)
            for floor, *_ in FLOORS:
                jobs[(floor, model)] = pool.submit(simulate, exe, device(floor, model), window)
            for floor in ("graphite", "delrin"):
                jobs[("reverse", floor, model)] = pool.submit(reverse_speed, exe, floor, model)
        got = {k: v.result() for k, v in jobs.items()}
    pct = lambda j: " / ".join(f"{100 * c:.0f}" for c in j["contact_fraction"])  # noqa: E731
    rows = []
    c, r = got[("copper", "compliant")], got[("copper", "rigid")]
    rows.append(("contact duty cycle on copper, foot 0 / 1 (trailing / leading) (e = 0.6)", "%", "32 / 51", "-", pct(c), pct(r), "-",
                 " / ".join(f"{100 * x / m:.2f}" for x, m in zip(c["contact_fraction"], (32, 51)))))
    for floor, name, mu, measured, fea, forces in FLOORS:
        j = got[(floor, "compliant")]
        held = [f / c if c > 0 else float("nan") for f, c in zip(j["contact_force_mean_n"], j["contact_fraction"])]
        peak = " / ".join(f"{v:.3f}" for v in j["contact_force_peak_n"])
        rows.append((f"force while in contact on {name}, foot 0 / 1 (gallop: mean; peak)", "N", "-",
                     f"{forces[0]} / {forces[1]}", " / ".join(f"{v:.3f}" for v in held) + f"; peak {peak}", "-", "-",
                     "(FEA, mean) " + " / ".join(
                         f"{v / float(m):.2f}" for v, m in zip(held, forces))))
    for floor, name, mu, measured, fea, forces in FLOORS:
        c, r = got[(floor, "compliant")], got[(floor, "rigid")]
        rows.append((f"forward speed on {name} (mu {mu})", "m/s", measured, fea, num(c["speed_m_s"], ".4f"),
                     num(r["speed_m_s"], ".4f"), f"{num(c['speed_stderr_m_s'], '.1g')} / {num(r['speed_stderr_m_s'], '.1g')}",
                     f"{c['speed_m_s'] / float(measured):.2f} / {r['speed_m_s'] / float(measured):.2f}"))
    for floor, measured, fea in (("graphite", "about -0.001", "-"), ("delrin", "-", "-0.0007")):
        c, r = got[("reverse", floor, "compliant")], got[("reverse", floor, "rigid")]
        ref = -0.001 if floor == "graphite" else -0.0007
        rows.append((f"reverse speed on {floor} (FE mode 3, zeta 0.000466)", "m/s", measured, fea, f"{c[0]:.5f}",
                     f"{r[0]:.5f}", f"{c[1]:.1g} / {num(r[1], '.1g')}",
                     f"{c[0] / ref:.1f} / {r[0] / ref:.1f}" + (" (FEA)" if floor == "delrin" else "")))
    return rows


HEADER = ("| quantity | unit | thesis measured | thesis FEA | gallop: compliant, Mindlin | gallop: rigid | "
          "gallop's error | gallop / thesis |\n|---|---|---|---|---|---|---|---|\n")


def table(rows):
    return HEADER + "".join("| " + " | ".join(r) + " |\n" for r in rows)


def parse_table(text):
    """{quantity: row cells} of the first table in text."""
    out = {}
    for line in text.splitlines():
        cells = [c.strip() for c in line.strip().strip("|").split("|")]
        if len(cells) == 8 and cells[0] not in ("quantity", "---"):
            out[cells[0]] = cells
    return out


def check(rows, path):
    try:
        with open(path) as f:
            shipped = parse_table(f.read())
    except OSError as e:
        sys.exit(f"{PROG}: {path}: {e.strerror}")
    drift = 0
    for r in rows:
        old = shipped.get(r[0])
        if old is None:
            print(f"{PROG}: {path}: no row '{r[0]}'", file=sys.stderr)
            drift += 1
        elif old != list(r):
            print(f"{PROG}: {path}: row '{r[0]}' drifted:\n  table: {old}\n  now:   {list(r)}", file=sys.stderr)
            drift += 1
    if drift:
        return 1
    print(f"{PROG}: {len(rows)} fast rows of {path} reproduced")
    return 0


NOTES = """
Notes on the rows:
- Frequencies: the analytic Euler-Bernoulli beam is gallop's default (the thesis' own
  model); the FE frame (model.beam=fe) resolves the patch, and finds the thesis' reverse
  "third mode" to be the first extensional mode (results/README.md, "The beam").
- Amplitudes: the feet are calibrated to the LDV's 0.45 um (the target row is not a
  prediction); the uniform beam cannot then match the ends and the centre as well (the
  free-free mode shape fixes their ratios).
- Duty cycles: the thesis measured them with copper contact plates; gallop's are the
  shares of the kept window each foot indents the floor (compliant) or sticks (rigid).
- Forces: the FEA's (Table 3) force while a foot is in contact; gallop's is
  contact_force_mean_n / contact_fraction, compliant only (rigid impacts are impulses).
- Forward speeds: one release (13.75 um, phase 0), heave-only, each floor's Table 4 mu;
  compliant: 20000 contacts of transient and 20000 kept; rigid: 2000 and 4000 impacts
  (its flights last ~1000 drive periods: 169 s simulated). The error is the batch-means
  standard error (compliant / rigid). results/speed/ has four releases and three
  restitutions.
- The ratio column takes a range's middle (0.45 um, 0.17 um, 3 um).
- Reverse speeds: the feet never leave the floor, so the speed is the surge's mean over
  [T/2, T] of one release, T = 64000 drive periods (0.77 s); the error is its change to
  [T, 2T] (the drift left). On the rigid floor foot 0 chatters: a window of 2000 + 4000
  impacts, batch means. The rigid floor's reverse speed is forward (the sign the
  compliant model corrects: results/speed/README.md).
"""


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out", help="write the Markdown here (default: print it)")
    p.add_argument("--fast", action="store_true", help="only the rows that need no simulation")
    p.add_argument("--check", metavar="FILE", help="compare the computed rows with FILE's table; exit 1 on drift")
    p.add_argument("--threads", type=int, default=2, help="simulations at once (each one thread)")
    a = p.parse_args(argv)
    if a.threads < 1:
        p.error("--threads: at least 1")
    exe = require_gallop(PROG)
    rows = fast_rows(exe)
    if not a.fast:
        rows += slow_rows(exe, a.threads)
    if a.check:
        return check(rows, a.check)
    version = run_json_or_exit(exe, ["modes"], PROG)["provenance"]["version"]
    text = ("# The thesis' measurements beside gallop's\n\n"
            "Regenerate with `tools/results.sh thesis` (`tools/plot thesis-table --out results/thesis/README.md`, "
            "about 3 minutes on 2 cores); `ctest -R thesis_table` recomputes the rows that need no simulation and "
            f"fails if they drift from this table. Made by gallop {version}.\n\n"
            "The design: the nominal crawler (30 V at f1, zeta 0.001, heave-only) at the LDV-calibrated amplitude "
            f"(drive.amplitude_scale {CALIBRATED}), e = 0.6. Thesis: Paper II, Tables 2-4 and its LDV scan "
            "(docs/model.md s.7).\n\n" + table(rows) + NOTES)
    if a.out:
        rd.write_text(a.out, text)
    else:
        sys.stdout.write(text)
    return 0
