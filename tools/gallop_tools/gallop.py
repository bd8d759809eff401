"""The gallop binary, as the tools call it: $GALLOP, else build/gallop of this checkout."""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))  # the checkout


def find_gallop():
    """The gallop binary: $GALLOP, else build/gallop of this checkout; None if neither runs."""
    for c in (os.environ.get("GALLOP", ""), os.path.join(ROOT, "build", "gallop")):
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


# The thesis' Paper I model written out (rigid floor, zeta 0.001, uncalibrated): the base
# of every table and run in tools/ that sets drive.amplitude_scale itself (the tool's
# default design is the device, already calibrated by damping.added_zeta).
PAPER1_CONFIG = os.path.join(ROOT, "studies", "designs", "thesis_paper1.toml")


def require_gallop(prog):
    """find_gallop(), or exit 2 naming where it looked."""
    exe = find_gallop()
    if exe is None:
        where = os.environ.get("GALLOP") or os.path.join(ROOT, "build", "gallop")
        sys.exit(f"{prog}: no gallop binary at {where} (build it, or set GALLOP)")
    return exe


def run_json(args, timeout=20):
    """`gallop ARGS --json` parsed, or None when there is no binary or it fails (the
    optional look-ups of the plots: units, mode nodes)."""
    exe = find_gallop()
    if exe is None:
        return None
    try:
        out = subprocess.run([exe] + args + ["--json"], capture_output=True, text=True, timeout=timeout)
    except (OSError, subprocess.SubprocessError):
        return None
    if out.returncode != 0:
        return None
    try:
        return json.loads(out.stdout)
    except ValueError:
        return None


def run_json_or_exit(exe, args, prog):
    """`EXE ARGS --json` parsed; exits naming the command when it fails (the tables' runs)."""
    cmd = [exe] + args + ["--json"]
    out = subprocess.run(cmd, capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit(f"{prog}: {' '.join(cmd)} failed: {out.stderr.strip()}")
    return json.loads(out.stdout)


# Units of the design keys (as `gallop params --json` prints them), for axis labels.
# unit_of() asks the binary first (every key it knows, with its unit); this table is the
# fallback when no binary can be run.
UNITS = {
    "table.gamma": "-", "table.frequency": "Hz", "table.mass": "kg",
    "stator.length": "m", "stator.width": "m", "stator.thickness": "m",
    "stator.youngs_modulus": "Pa", "stator.density": "kg/m^3", "stator.poisson": "-",
    "pzt.length": "m", "pzt.thickness": "m", "pzt.youngs_modulus": "Pa",
    "pzt.density": "kg/m^3", "pzt.d31": "m/V", "pzt.start": "m",
    "feet.positions": "m", "feet.fractions": "-", "feet.radius": "m",
    "drive.voltage": "V", "drive.mode": "-", "drive.frequency": "Hz",
    "drive.amplitude_scale": "-", "damping.zeta": "-",
    "contact.restitution": "-", "contact.stiffness": "N/m^1.5",
    "floor.youngs_modulus": "Pa", "floor.poisson": "-",
    "init.height": "m", "init.velocity": "m/s", "init.pitch": "rad", "init.pitch_rate": "rad/s",
}
_BINARY_UNITS = {}  # command -> {name: unit}, read once per process


def _units_from_binary(command, list_field, name_field):
    """{name: unit} from `gallop COMMAND --json`'s list `list_field` (empty without a binary)."""
    if command not in _BINARY_UNITS:
        j = run_json([command])
        table = {}
        if isinstance(j, dict):
            for item in j.get(list_field, []):
                if isinstance(item, dict) and name_field in item and "unit" in item:
                    table[item[name_field]] = item["unit"]
        _BINARY_UNITS[command] = table
    return _BINARY_UNITS[command]


def unit_of(key):
    """A design key's unit (an element key, feet.positions[1], its list's): from `gallop
    params --json` when a binary runs, else UNITS."""
    key = key.split("[", 1)[0]
    return _units_from_binary("params", "keys", "key").get(key, UNITS.get(key, ""))


# Units of the sweep CSV's result columns (as `gallop columns --json` prints them, "1":
# dimensionless), the fallback of column_unit() when no binary can be run.
COLUMN_UNITS = {
    "period": "impacts", "cycles": "drive periods", "lyapunov": "1/section point", "floquet_modulus_max": "1",
    "max_height_m": "m", "gamma_0": "1", "gamma_1": "1", "contact_fraction_0": "1", "contact_fraction_1": "1",
    "contact_force_mean_n_0": "N", "contact_force_mean_n_1": "N", "contact_force_peak_n_0": "N",
    "contact_force_peak_n_1": "N", "max_pitch_rad": "rad", "max_pitch_run_rad": "rad",
    "mean_indentation_m_0": "m", "mean_indentation_m_1": "m", "speed_m_s": "m/s", "speed_stderr_m_s": "m/s",
    "slip_fraction_0": "1", "slip_fraction_1": "1", "periodic_fraction": "1", "top_fraction": "1",
    "chaotic_fraction": "1", "speed_min_m_s": "m/s", "speed_mean_m_s": "m/s", "speed_max_m_s": "m/s",
    "rigid_sink_ratio": "1", "tolerance_speed_min_m_s": "m/s", "tolerance_speed_max_m_s": "m/s",
    "tolerance_class_kept": "1", "tolerance_designs": "count",
}


def column_unit(name):
    """A sweep CSV column's unit: from `gallop columns --json` when a binary runs, else COLUMN_UNITS."""
    return _units_from_binary("columns", "columns", "name").get(name, COLUMN_UNITS.get(name, ""))
