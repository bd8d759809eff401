"""The one entry point of gallop's Python tools: `tools/plot COMMAND ARGS...` (that launcher
picks the interpreter; `python3 -m gallop_tools` with tools/ on the path does the same)."""
import importlib
import sys

# name, module, what the interpreter must import, one line of help (and, for the plots, an example)
COMMANDS = [
    ("map", "plot_map", ("matplotlib", "numpy"), "a gallop sweep CSV: motion class and P/K over its one or two axes",
     "tools/plot map results/quickstart.csv --out map.png --log-x [--mark X,Y[,LABEL]] [--slice KEY=VALUE]"),
    ("orbit", "plot_orbit", ("matplotlib", "numpy"), "a gallop orbit CSV: bifurcation diagram with a class strip",
     "tools/plot orbit orbit.csv --key table.gamma --out orbit.png"),
    ("section", "plot_section", ("matplotlib",), "gallop simulate --section CSV(s): impact phase against impact speed",
     "tools/plot section section.csv [more.csv ...] --out section.png"),
    ("basins", "plot_basins", ("matplotlib", "numpy"),
     "a gallop basins CSV: basin map, stacked basin fractions, or a [basins] sweep's periodic share",
     "tools/plot basins results/basins/table_census.csv --out basins.png"),
    ("speed", "plot_speed", ("matplotlib", "numpy"),
     "a gallop sweep CSV (format 5): forward speed over its axes, periodic points marked",
     "tools/plot speed results/friction/speed_feet.csv --out speed.png [--slice KEY=VALUE] [--describe]"),
    ("tolerance", "plot_tolerance", ("matplotlib", "numpy"),
     "a gallop sweep CSV with [tolerance]: speed, its range over the tolerance, the share keeping the class",
     "tools/plot tolerance results/friction/speed_feet.csv --out tolerance.png [--robust 0.2] [--slice KEY=VALUE]"),
    ("load-curve", "plot_load_curve", ("matplotlib",),
     "a gallop sweep over load.force (format 7): speed and output power against the load, stall force, max power",
     "tools/plot load-curve results/load/load_curve_nylon.csv --out load.png"),
    ("summary", "summarize_sweep", (), "class fractions and commonest periods of sweep CSVs, as Markdown", None),
    ("compliant-table", "compliant_table", (), "results/compliant/floors.csv beside the thesis' tables, as Markdown",
     None),
    ("friction-tables", "friction_tables", (),
     "runs gallop simulate: the forward speed beside the thesis' Tables 3 and 4, and the reverse drive", None),
    ("speed-runs", "speed_runs", (),
     "runs gallop simulate: the operating point's doubled-window checks and the reverse drive (results/speed)", None),
    ("speed-table", "speed_table", (), "results/speed/ beside the thesis' Tables 3 and 4, as Markdown", None),
    ("thesis-table", "thesis_table", (),
     "runs gallop: every measurement and FEA figure of the thesis beside gallop's (results/thesis/)", None),
    ("reclassified", "reclassified", (),
     "runs gallop basins/simulate: old vs new sweep CSVs, share test and the census audit of changed points (issue 29)",
     None),
    ("nominal-summary", "nominal_summary", (), "results/nominal/summary.csv from the nominal runs' JSON", None),
    ("lyapunov-check", "lyapunov_check", (), "a heave-only run's Lyapunov exponent recomputed from its section", None),
    ("stable-points", "table_stable_points", (),
     "closed-form period-1 orbits of the bouncing ball and their Floquet multipliers (CSV rows)", None),
    ("check-readme-numbers", "check_readme_numbers", ("numpy",),
     "the READMEs' quoted numbers against results/, and their links", None),
    ("check-plane-stress", "check_plane_stress", ("numpy", "scipy"),
     "an independent 2-D plane-stress FE check of the stator's modes", None),
]
BY_NAME = {c[0]: c for c in COMMANDS}
NO_INTERPRETER = 3  # exit code when no Python can run a command; a check's is 77 (CTest: skipped)


def usage():
    lines = ["usage: tools/plot COMMAND ARGS...   (tools/plot COMMAND --help: its options)", ""]
    for name, _, needs, text, example in COMMANDS:
        lines.append(f"  {name:21s}{text}")
        if example:
            lines.append(f"  {'':21s}{example}")
    lines += ["",
              "Runs with a Python that has what the command needs (matplotlib for the plots, numpy or",
              "scipy for the checks, the standard library for the rest): $GALLOP_PYTHON if set, else",
              "/usr/bin/python3, python3 or python, the first that has it. PNGs are 160 dpi (basins 150)",
              "unless --dpi says otherwise; axes are linear unless --log-x / --log-y; a sweep of more axes",
              "than a plot draws needs --slice KEY=VALUE per extra axis; --describe prints a figure's title,",
              "labels and legends as JSON. Commands that run gallop use $GALLOP, else build/gallop. CSVs are",
              "read with pandas (pd.read_csv(path, comment=\"#\")) where it is installed, else with csv."]
    return "\n".join(lines)


def can_run(name):
    """Exit code 0 when this interpreter can run command `name`; else print what it lacks
    and return the launcher's exit code for "no interpreter" (2: no such command)."""
    if name in ("help", "-h", "--help"):
        return 0
    if name not in BY_NAME:
        print(f"tools/plot: {name}: no such command ({', '.join(BY_NAME)})")
        return 2
    missing = []
    for module in BY_NAME[name][2]:
        try:
            importlib.import_module(module)
        except Exception:  # noqa: BLE001 - a broken install counts as missing
            missing.append(module)
    if not missing:
        return 0
    print(" and ".join(missing))
    return 77 if name.startswith("check-") else NO_INTERPRETER


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if not argv:
        print(usage(), file=sys.stderr)
        return 2
    if argv[0] in ("-h", "--help", "help"):
        print(usage())
        return 0
    if argv[0] == "--can-run":
        return can_run(argv[1] if len(argv) > 1 else "")
    if argv[0] not in BY_NAME:
        print(f"tools/plot: {argv[0]}: no such command ({', '.join(BY_NAME)})", file=sys.stderr)
        return 2
    module = importlib.import_module(f".{BY_NAME[argv[0]][1]}", __package__)
    return module.main(argv[1:]) or 0
