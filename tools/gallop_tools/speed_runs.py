"""The operating point's checks: the forward speed with a doubled window, and the reverse drive.

  tools/plot speed-runs --out-dir results/speed [--threads 2]   (GALLOP: the binary, default build/gallop)

Runs `gallop simulate --json` (the studies' design: nominal crawler, compliant contact,
the thesis' LDV-calibrated drive.amplitude_scale 0.17454867847972394, released from
13.75 um) and writes
- doubled.csv: every point of studies/speed_compliant*.toml at its first release
  (init.phase 0) again with the window doubled (40000 contacts of transient, 40000
  kept, max 200000 periods), to compare with the study's 20000 + 20000;
- reverse.csv: the reverse drive (the FE frame's first extensional mode, drive.mode = 3
  at 83.40 kHz, with the thesis' reverse damping 0.000466): its feet never leave a
  polymer floor, so a run has no section points to batch the speed over. The speed is
  read from the surge at three horizons T/2, T, 2T (T = 64000 periods, 0.77 s; the
  surge settles over ~0.3 s) as the mean over [T/2, T] and over [T, 2T]: their
  difference is the drift left. Delrin, Nylon and Plexiglas at e = 0.6 (the thesis
  measured it on graphite, which has no preset), Mindlin and rigid tangential contact,
  heave-only, and Delrin with pitch (Mindlin) and at e = 0.3 / 0.9.
Deterministic: the same binary gives the same files.
"""
import argparse
import concurrent.futures
import csv
import os

from .gallop import PAPER1_CONFIG, require_gallop, run_json_or_exit

PROG = "tools/plot speed-runs"

CALIBRATED = "0.17454867847972394"
FLOOR_MU = {"delrin": "0.25", "nylon": "0.30", "plexiglas": "0.50"}
BASE = ["contact.model=compliant", f"drive.amplitude_scale={CALIBRATED}", "init.height=13.75e-6"]
DOUBLED = ["--transient", "40000", "--impacts", "40000", "--max-periods", "200000"]
REVERSE = ["model.beam=fe", "drive.mode=3", "damping.zeta=0.000466"]
REVERSE_T = 64000  # drive periods


def body_sets(floor, body):
    """Design keys of one column: heave_mindlin, heave_rigid or pitch_mindlin."""
    sets = [f"floor.material={floor}"]
    if body == "heave_rigid":
        sets.append("contact.tangential=rigid")
    else:
        sets.append("contact.tangential=mindlin")
    if body == "pitch_mindlin":
        sets += ["model.pitch=true", f"friction.coefficient={FLOOR_MU[floor]}"]
    return sets


def simulate(exe, sets, run):
    return run_json_or_exit(exe, ["simulate", "--config", PAPER1_CONFIG] + [a for kv in BASE + sets for a in ("--set", kv)]
                            + run, PROG)


def doubled_row(exe, floor, body, e):
    j = simulate(exe, body_sets(floor, body) + [f"contact.restitution={e}"], DOUBLED)
    return dict(floor=floor, body=body, restitution=e, cls=j["class"], speed=j["speed_m_s"],
                stderr=j["speed_stderr_m_s"], slip_0=j["slip_fraction"][0], slip_1=j["slip_fraction"][1],
                contact_0=j["contact_fraction"][0], contact_1=j["contact_fraction"][1], simulated_s=j["simulated_s"],
                run_end=j["run_end"], version=j["provenance"]["version"])


def reverse_row(exe, floor, body, e):
    sets = body_sets(floor, body) + REVERSE + [f"contact.restitution={e}"]
    # transient 0: the window starts at the release, so speed x simulated time is the surge X(t).
    runs = [simulate(exe, sets, ["--transient", "0", "--impacts", "1000", "--max-periods", str(n)])
            for n in (REVERSE_T // 2, REVERSE_T, 2 * REVERSE_T)]
    x = [j["speed_m_s"] * j["simulated_s"] for j in runs]
    t = [j["simulated_s"] for j in runs]
    j = runs[-1]
    return dict(floor=floor, body=body, restitution=e, cls=j["class"], frequency_hz=j["drive_frequency_hz"],
                t_half_s=t[0], t_s=t[1], t_double_s=t[2], speed_first=(x[1] - x[0]) / (t[1] - t[0]),
                speed_second=(x[2] - x[1]) / (t[2] - t[1]), speed_from_release=j["speed_m_s"],
                slip_0=j["slip_fraction"][0], slip_1=j["slip_fraction"][1], contact_0=j["contact_fraction"][0],
                contact_1=j["contact_fraction"][1], gamma_0=j["gamma"][0], gamma_1=j["gamma"][1],
                impacts=j["impacts"], run_end=j["run_end"], version=j["provenance"]["version"])


def write(path, rows, fields, what):
    with open(path, "w", newline="") as f:
        f.write(f"# gallop speed-runs {what} version={rows[0]['version']}\n")
        f.write("# made by: tools/plot speed-runs --out-dir results/speed\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow([k if k != "cls" else "class" for k in fields])
        for r in rows:
            w.writerow([repr(r[k]) if isinstance(r[k], float) else ("" if r[k] is None else r[k]) for k in fields])


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out-dir", required=True)
    p.add_argument("--threads", type=int, default=2, help="simulations at once (each one thread)")
    a = p.parse_args(argv)
    if a.threads < 1:
        p.error("--threads: at least 1")
    exe = require_gallop(PROG)
    os.makedirs(a.out_dir, exist_ok=True)
    doubled = [(f, b, e) for f in FLOOR_MU for b in ("heave_mindlin", "heave_rigid", "pitch_mindlin")
               for e in ("0.3", "0.6", "0.9")]
    reverse = [(f, b, "0.6") for f in FLOOR_MU for b in ("heave_mindlin", "heave_rigid")]
    reverse += [("delrin", "pitch_mindlin", "0.6")]
    reverse += [("delrin", b, e) for b in ("heave_mindlin", "heave_rigid") for e in ("0.3", "0.9")]
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.threads) as pool:
        rev = list(pool.map(lambda c: reverse_row(exe, *c), reverse))
        dbl = list(pool.map(lambda c: doubled_row(exe, *c), doubled))
    write(os.path.join(a.out_dir, "doubled.csv"), dbl,
          ["floor", "body", "restitution", "cls", "speed", "stderr", "slip_0", "slip_1", "contact_0", "contact_1",
           "simulated_s", "run_end"], "doubled window: " + " ".join(DOUBLED))
    write(os.path.join(a.out_dir, "reverse.csv"), rev,
          ["floor", "body", "restitution", "cls", "frequency_hz", "gamma_0", "gamma_1", "t_half_s", "t_s",
           "t_double_s", "speed_first", "speed_second", "speed_from_release", "slip_0", "slip_1", "contact_0",
           "contact_1", "impacts", "run_end"], f"reverse drive: {' '.join(REVERSE)}, horizons {REVERSE_T // 2}, "
          f"{REVERSE_T}, {2 * REVERSE_T} periods")
    print(f"{PROG}: wrote {a.out_dir}/doubled.csv ({len(dbl)} runs) and reverse.csv ({len(rev)} x 3 runs)")
    return 0
