"""The forward speed next to the thesis' Tables 3 and 4 (Paper II), and the reverse drive.

  tools/plot friction-tables --out-dir results/friction     (GALLOP: the binary, default build/gallop)

Runs `gallop simulate --json` for the three floors of the tables (Delrin, Nylon,
Plexiglas: mu = 0.25 / 0.30 / 0.50, the floor presets) at e = 0.3, 0.6, 0.9, at the
model's own amplitude and at the thesis' LDV-calibrated one
(drive.amplitude_scale = 0.17454867847972394, studies/thesis_calibrated.toml), rigid
heave-only contact with Coulomb friction, and rigid heave + pitch (the friction moment
coupled in; friction.coefficient set to the floor's mu, which a pitching body needs); then
the reverse drive (the FE frame's first
extensional mode, drive.mode = 3, with the thesis' reverse damping 0.000466, and the
analytic beam's mode 2 for contrast). Writes thesis_tables.csv (every run) and
thesis_tables.md (the tables side by side), and pitch_speeds.md (the "With pitch" table
of results/friction/README.md: heave + pitch at 30 / 10 / 3 V, mu 0.25 / 0.30 / 0.50, e = 0.5, calibrated).
Deterministic: the same binary gives the same files.
"""
import argparse
import csv
import os

from .gallop import PAPER1_CONFIG, require_gallop, run_json_or_exit

PROG = "tools/plot friction-tables"

CALIBRATED = "0.17454867847972394"
FLOORS = [("delrin", 0.25, "0.08", "15% / 30%", "0.048"), ("nylon", 0.30, "0.08", "18% / 33%", "0.067"),
          ("plexiglas", 0.50, "0.11", "30% / 60%", "0.110")]
RUN = ["--transient", "2000", "--impacts", "1000"]


def simulate(exe, sets):
    return run_json_or_exit(exe, ["simulate", "--config", PAPER1_CONFIG] + [a for kv in sets for a in ("--set", kv)] + RUN,
                            PROG)


def fmt(v, spec):
    return "" if v is None else format(v, spec)


def main(argv):
    p = argparse.ArgumentParser(prog=PROG, description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--out-dir", required=True)
    a = p.parse_args(argv)
    exe = require_gallop(PROG)
    os.makedirs(a.out_dir, exist_ok=True)
    rows = []
    for contact in ("rigid", "compliant", "rigid_pitch"):
        for amplitude, scale in (("model", "1"), ("calibrated", CALIBRATED)):
            for floor, mu, *_ in FLOORS:
                for e in ("0.3", "0.6", "0.9"):
                    sets = [f"contact.model={contact.split('_')[0]}", f"drive.amplitude_scale={scale}",
                            f"floor.material={floor}", f"contact.restitution={e}"]
                    if contact == "rigid_pitch":
                        sets += ["model.pitch=true", f"friction.coefficient={mu}"]
                    j = simulate(exe, sets)
                    rows.append(dict(case="forward", contact=contact, amplitude=amplitude, floor=floor, mu=mu,
                                     restitution=e, beam="analytic", mode="1", frequency_hz=j["drive_frequency_hz"],
                                     gamma_0=j["gamma"][0], gamma_1=j["gamma"][1], cls=j["class"],
                                     period=j["period"], cycles=j["cycles"], speed=j["speed_m_s"],
                                     stderr=j["speed_stderr_m_s"], contact_0=j["contact_fraction"][0],
                                     contact_1=j["contact_fraction"][1], slip_0=j["slip_fraction"][0],
                                     slip_1=j["slip_fraction"][1], version=j["provenance"]["version"]))
    reverse = [("fe", "1", None), ("fe", "3", "0.000466"), ("analytic", "2", None)]
    for amplitude, scale in (("model", "1"), ("calibrated", CALIBRATED)):
        for (beam, mode, zeta), contact in [(r, "rigid") for r in reverse] + [(reverse[1], "rigid_pitch")]:
            sets = [f"drive.amplitude_scale={scale}", f"model.beam={beam}", f"drive.mode={mode}",
                    "floor.material=delrin", "contact.restitution=0.6"]
            if zeta:
                sets.append(f"damping.zeta={zeta}")
            if contact == "rigid_pitch":
                sets += ["model.pitch=true", "friction.coefficient=0.25"]
            j = simulate(exe, sets)
            rows.append(dict(case="forward" if mode == "1" else "reverse", contact=contact, amplitude=amplitude,
                             floor="delrin", mu=0.25, slip_0=j["slip_fraction"][0], slip_1=j["slip_fraction"][1],
                             restitution="0.6", beam=beam, mode=mode, frequency_hz=j["drive_frequency_hz"],
                             gamma_0=j["gamma"][0], gamma_1=j["gamma"][1], cls=j["class"], period=j["period"],
                             cycles=j["cycles"], speed=j["speed_m_s"], stderr=j["speed_stderr_m_s"],
                             contact_0=j["contact_fraction"][0], contact_1=j["contact_fraction"][1],
                             version=j["provenance"]["version"]))
    fields = ["case", "contact", "amplitude", "beam", "mode", "frequency_hz", "floor", "mu", "restitution", "gamma_0",
              "gamma_1", "cls", "period", "cycles", "speed", "stderr", "contact_0", "contact_1", "slip_0", "slip_1"]
    with open(os.path.join(a.out_dir, "thesis_tables.csv"), "w", newline="") as f:
        f.write(f"# gallop friction tables version={rows[0]['version']} run: {' '.join(RUN)}\n")
        f.write("# made by: tools/plot friction-tables --out-dir results/friction\n")
        w = csv.writer(f, lineterminator="\n")
        w.writerow([k if k != "cls" else "class" for k in fields] )
        for r in rows:
            w.writerow([r[k] if not isinstance(r[k], float) else repr(r[k]) for k in fields])
    with open(os.path.join(a.out_dir, "thesis_tables.md"), "w") as f:
        f.write("<!-- made by tools/plot friction-tables; gallop " + rows[0]["version"] + " -->\n")

        def forward(contact, amplitude, floor):
            return [r for r in rows if r["case"] == "forward" and r["beam"] == "analytic" and r["contact"] == contact
                    and r["amplitude"] == amplitude and r["floor"] == floor]

        def speeds(sel):
            return " / ".join(f"{r['speed']:.3f}" + ("*" if r["cls"] == "out_of_model" else "") for r in sel)

        for amplitude, what in (("calibrated", "at the thesis' LDV-calibrated amplitude (feet 0.45 um, Gamma ~1700)"),
                                ("model", "at the model's own amplitude (feet 2.6 um, Gamma ~1e4)")):
            f.write(f"\nSpeed {what}, m/s, at e = 0.3 / 0.6 / 0.9 (standard errors in thesis_tables.csv); "
                    "duty cycle = each foot's share of time in contact (foot 0 / foot 1, trailing / leading), at e = 0.6:\n\n")
            f.write("| floor (mu) | thesis FEA (Table 3) | thesis measured (Table 4) | gallop rigid | gallop compliant "
                    "(Hertz) | gallop rigid, heave + pitch | duty: thesis FEA | duty: measured | duty: gallop rigid | "
                    "duty: gallop compliant | duty: gallop rigid + pitch |\n"
                    "|---|---|---|---|---|---|---|---|---|---|---|\n")
            for floor, mu, fea, duty, measured in FLOORS:
                rig, com = forward("rigid", amplitude, floor), forward("compliant", amplitude, floor)
                pit = forward("rigid_pitch", amplitude, floor)
                d_r = [r for r in rig if r["restitution"] == "0.6"][0]
                d_c = [r for r in com if r["restitution"] == "0.6"][0]
                d_p = [r for r in pit if r["restitution"] == "0.6"][0]
                f.write(f"| {floor} ({mu:.2f}) | {fea} | {measured} | {speeds(rig)} | {speeds(com)} | {speeds(pit)} | "
                        f"{duty} | 32% / 51% | "
                        f"{100 * d_r['contact_0']:.0f}% / {100 * d_r['contact_1']:.0f}% | "
                        f"{100 * d_c['contact_0']:.0f}% / {100 * d_c['contact_1']:.0f}% | "
                        f"{100 * d_p['contact_0']:.0f}% / {100 * d_p['contact_1']:.0f}% |\n")
            f.write("\n\\* the pitch passed 0.1 rad: `out_of_model`, the small-angle equations' speed, not a crawler's.\n")
        f.write("\nThe reverse drive, rigid floor, Delrin, e = 0.6:\n\n| drive | beam, mode | frequency (kHz) | foot Gamma | gallop speed, calibrated (m/s) | "
                "gallop speed, model amplitude (m/s) | thesis |\n|---|---|---|---|---|---|---|\n")
        for (beam, mode, zeta), contact in [(r, "rigid") for r in reverse] + [(reverse[1], "rigid_pitch")]:
            sel = {r["amplitude"]: r for r in rows if r["beam"] == beam and r["mode"] == mode and
                   (r["case"] == "reverse" or beam == "fe") and r["floor"] == "delrin" and r["restitution"] == "0.6"
                   and not (beam == "analytic" and mode == "1") and r["contact"] == contact}
            m, c = sel["model"], sel["calibrated"]
            what = ("forward (mode 1)" if mode == "1" else "reverse") + (", heave + pitch" if contact == "rigid_pitch" else "")
            thesis = {"1": "0.08 FEA, 0.048 measured (Delrin)", "3": "-0.0007 FEA (Delrin), about -0.001 measured",
                      "2": "(the analytic beam's mode 2 is not the thesis' reverse mode)"}[mode]
            f.write(f"| {what} | {beam}, {mode}{', zeta ' + zeta if zeta else ''} | {m['frequency_hz'] / 1e3:.2f} | "
                    f"{c['gamma_0']:.3g} / {c['gamma_1']:.3g} (calibrated) | {c['speed']:.4g} +/- {c['stderr']:.2g} | "
                    f"{m['speed']:.4g} +/- {m['stderr']:.2g} | {thesis} |\n")
    pitch_table(exe, os.path.join(a.out_dir, "pitch_speeds.md"))
    print(f"{PROG}: wrote {a.out_dir}/thesis_tables.csv, thesis_tables.md ({len(rows)} runs) and pitch_speeds.md")
    return 0


PITCH_MU = ("0.25", "0.30", "0.50")


def pitch_row(exe, volts):
    """One row of results/friction/README.md's "With pitch" table: heave + pitch on the rigid floor, the
    calibrated amplitude, the default release, e = 0.5, each mu."""
    cells, classes, pitch = [], set(), []
    for mu in PITCH_MU:
        j = simulate(exe, [f"drive.amplitude_scale={CALIBRATED}", f"drive.voltage={volts}", "model.pitch=true",
                           f"friction.coefficient={mu}", "contact.restitution=0.5"])
        cells.append(f"{j['speed_m_s']:.2g} +/- {j['speed_stderr_m_s']:.1g}")
        classes.add(j["class"])
        pitch.append(j["max_pitch_run_rad"])
    lo, hi = min(pitch), max(pitch)
    span = f"{lo:.2g} rad" if f"{lo:.2g}" == f"{hi:.2g}" else f"{lo:.2g}-{hi:.2g} rad"
    return f"| {volts} V | " + " | ".join(cells) + f" | {', '.join(sorted(classes))}, {span} |"


def pitch_table(exe, path):
    """results/friction/README.md's "With pitch" table (checked there by tools/plot check-readme-numbers)."""
    lines = ["| drive | mu = 0.25 | mu = 0.30 | mu = 0.50 | class, largest pitch |", "|---|---|---|---|---|"]
    lines += [pitch_row(exe, v) for v in ("30", "10", "3")]
    with open(path, "w") as f:
        f.write("<!-- made by tools/plot friction-tables: heave + pitch, rigid floor, drive.amplitude_scale "
                f"{CALIBRATED}, default release, e = 0.5, {' '.join(RUN)}; speeds in m/s -->\n")
        f.write("\n".join(lines) + "\n")
