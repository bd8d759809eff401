"""Reading gallop's CSV outputs without pandas (Debian's python3 has numpy and
matplotlib only). Used by tools/plot_map.py, tools/plot_orbit.py,
tools/summarize_sweep.py, tools/crawler_windows.py and tools/crawler_alternating.py
(read_branch: a `gallop continue` branch with every section point of each orbit).

A sweep CSV (see the header comment of studies/quickstart.toml) is
    # gallop sweep format=2 points=T shard=K/N fingerprint=HEX
    # version=V / # study=FILE fingerprint=HEX / # fixed: K=V ... / # run: ...
    index,<axis keys...>,class,period,cycles,lyapunov,...
    rows in grid order (a shard holds every N-th point).
Columns are read by name, so format 1 files (no out_of_model class, no
max_pitch_run_rad column) read as well.
"""
import csv
import json
import math
import os
import re
import subprocess
import sys

# Units of the design keys (as `gallop params --json` prints them), for axis labels.
# units() asks the binary first (every key it knows, with its unit); this table is the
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

# Plain-words names (with their mathtext symbol) shown before the key in axis labels.
NAMES = {
    "table.gamma": r"table acceleration $\Gamma$",
    "table.frequency": r"table frequency $f$",
    "contact.restitution": r"restitution $e$",
    "contact.stiffness": r"Hertz stiffness $K$",
    "drive.voltage": r"drive voltage $V$",
    "drive.frequency": r"drive frequency $f$",
    "drive.amplitude_scale": "amplitude scale",
    "stator.length": r"stator length $L$",
    "damping.zeta": r"modal damping $\zeta$",
    "init.height": "release height",
    "feet.positions": "foot position",
    "feet.fractions": "foot position / length",
}

# One palette for the motion classes, used by every figure (map, orbit strip, one-axis
# strips), and a separate one for P/K values and feet that shares no hue with it: the
# classes are greens, oranges, reds, pink, sand and black; P/K values blues, yellows and
# slates. A colour means one thing in every panel of every figure.
CLASS_ORDER = ["periodic", "periodic, sticks", "resting", "quasiperiodic", "chaotic", "aperiodic", "unsettled", "out_of_model", "failed"]
CLASS_COLOURS = {
    "periodic": "#009E73",       # bluish green: pure flight and impacts
    "periodic, sticks": "#7FD4B0",  # light green: a foot sticks on the orbit (the body rides the floor)
    "resting": "#D8C8A0",        # sand
    "quasiperiodic": "#E69F00",  # orange
    "chaotic": "#D55E00",        # vermillion
    "aperiodic": "#8B5A2B",      # brown
    "unsettled": "#CC79A7",      # reddish purple
    "out_of_model": "#000000",   # pitch past the small-angle bound: not a crawler's motion
    "failed": "#FF00FF",
}
UNKNOWN_CLASS_COLOUR = "#BBBBBB"
PERIOD_COLOURS = ["#08306B", "#2171B5", "#6BAED6", "#C6DBEF", "#F0E442",
                  "#B59F00", "#FFF7B0", "#3F4A7A", "#00CFFF", "#9FB3C8"]
OTHER_PERIODIC = "#8C8C8C"
NOT_PERIODIC = "#EEEEEE"
FOOT_COLOURS = ["#2171B5", "#B59F00", "#3F4A7A", "#6BAED6"]


def mathtext_unit(unit):
    """'kg/m^3' -> 'kg/m$^{3}$' (matplotlib mathtext superscripts)."""
    return re.sub(r"\^([-0-9.]+)", r"$^{\1}$", unit)


_UNITS_FROM_BINARY = None


def find_gallop():
    """The gallop binary: $GALLOP, else build/gallop of this checkout; None if neither runs."""
    cand = [os.environ.get("GALLOP", ""),
            os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "build", "gallop")]
    for c in cand:
        if c and os.path.isfile(c) and os.access(c, os.X_OK):
            return c
    return None


def run_gallop_json(args, timeout=20):
    """`gallop ARGS --json` parsed, or None when there is no binary or it fails."""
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


def unit_of(key):
    """A design key's unit: from `gallop params --json` when a binary runs, else UNITS."""
    global _UNITS_FROM_BINARY
    if _UNITS_FROM_BINARY is None:
        j = run_gallop_json(["params"])
        _UNITS_FROM_BINARY = {}
        if isinstance(j, dict):
            for k in j.get("keys", []):
                if isinstance(k, dict) and "key" in k and "unit" in k:
                    _UNITS_FROM_BINARY[k["key"]] = k["unit"]
    return _UNITS_FROM_BINARY.get(key, UNITS.get(key, ""))


RESULT_COLUMNS_START = "class"


class InputError(Exception):
    """A file that is not what the script expects: one line for stderr, exit 2."""


def fail(prog, message):
    print(f"{prog}: {message}", file=sys.stderr)
    sys.exit(2)


def label(key, unit=None, component=None):
    """Axis label: 'name (key) [unit]', the name and unit in mathtext."""
    unit = unit_of(key) if unit is None else unit
    name = NAMES.get(key)
    text = key if component is None else f"{key}[{component}]"
    if name:
        text = f"{name} ({text})"
    if unit and unit != "-":
        text += f" [{mathtext_unit(unit)}]"
    return text


def parse_first_line(line):
    """The `# gallop sweep k=v ...` line as a dict (empty when absent)."""
    meta = {}
    if not line.startswith("#"):
        return meta
    for word in line[1:].split():
        if "=" in word:
            k, v = word.split("=", 1)
            meta[k] = v
    return meta


def parse_provenance(comments):
    """The `#` lines of a gallop output as one dict: `# k=v k=v` lines give their
    fields (the first one wins), `# name: text` lines (command, non_default, fixed,
    run) give name -> text; `# gallop WHAT version=V` gives made_by=WHAT too."""
    meta = {}
    for line in comments:
        text = line[1:].strip()
        head, sep, rest = text.partition(":")
        if sep and " " not in head and "=" not in head:
            meta.setdefault(head, rest.strip())
            continue
        if text.startswith("gallop "):
            words = text.split()
            made_by = " ".join(w for w in words[1:] if "=" not in w)
            meta.setdefault("made_by", made_by)
        for k, v in parse_first_line(line).items():
            meta.setdefault(k, v)
    return meta


def provenance_subtitle(meta, width=110):
    """One line for a figure: the non-default (or fixed) keys and the gallop version."""
    keys = meta.get("non_default") or meta.get("fixed") or ""
    parts = []
    if keys:
        parts.append(keys if len(keys) <= width else keys[:width - 3] + "...")
    if meta.get("version"):
        parts.append(f"gallop {meta['version']}")
    return "; ".join(parts)


def _split_lines(path):
    """(comment lines, non-empty data lines) of a gallop CSV."""
    try:
        with open(path, newline="") as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e.strerror})")
    comments = [line for line in lines if line.startswith("#")]
    body = [line for line in lines if not line.startswith("#") and line.strip()]
    return comments, body


def _open_table(path):
    """(provenance, row reader, header) of a gallop CSV whose first data line is its header."""
    comments, body = _split_lines(path)
    if not body:
        raise InputError(f"{path}: empty (no header line)")
    reader = csv.reader(body)
    return parse_provenance(comments), reader, next(reader)


def _rows(path, reader, header):
    """The data rows after a header line, as dicts; a row of another width names its line."""
    rows = []
    for n, fields in enumerate(reader, start=2):
        if len(fields) != len(header):
            raise InputError(f"{path}: line {n}: {len(fields)} fields, header has {len(header)}")
        rows.append(dict(zip(header, fields)))
    return rows


def parse_mark(prog, text):
    """(x, y, label or None) of a --mark X,Y[,LABEL]; fails naming the option otherwise."""
    parts = text.split(",", 2)
    try:
        return float(parts[0]), float(parts[1]), (parts[2] if len(parts) > 2 else None)
    except (ValueError, IndexError):
        fail(prog, f"--mark {text}: expected X,Y[,LABEL]")


def save_figure(fig, path, dpi, prog):
    """Write a matplotlib figure, or fail with one line naming the file."""
    try:
        fig.savefig(path, dpi=dpi, bbox_inches="tight", pad_inches=0.15)
    except OSError as e:
        fail(prog, f"{path}: cannot write ({e.strerror})")


def read_sweep(path):
    """(meta, axis_keys, rows) of a sweep CSV; rows are dicts of strings."""
    comments, body = _split_lines(path)
    meta = parse_first_line(comments[0]) if comments else {}
    for k, v in parse_provenance(comments[1:]).items():  # version, study, fixed, run
        meta.setdefault(k, v)
    if not body:
        raise InputError(f"{path}: no header line (not a gallop sweep CSV)")
    reader = csv.reader(body)
    header = next(reader)
    if not header or header[0] != "index" or RESULT_COLUMNS_START not in header:
        raise InputError(f"{path}: header must start with 'index' and contain 'class' (not a gallop sweep CSV)")
    axes = header[1:header.index(RESULT_COLUMNS_START)]
    rows = []
    for n, fields in enumerate(reader, start=2):
        if len(fields) != len(header):
            raise InputError(f"{path}: line {n + 1}: {len(fields)} fields, header has {len(header)}")
        rows.append(dict(zip(header, fields)))
    return meta, axes, rows


def read_orbit(path):
    """(meta, rows) of a `gallop orbit` CSV: value,class,period,cycles,phase,velocity,foot."""
    meta, reader, header = _open_table(path)
    need = ["value", "class", "period", "cycles", "phase", "velocity", "foot"]
    missing = [c for c in need if c not in header]
    if missing:
        raise InputError(f"{path}: header lacks column(s) {','.join(missing)} (expected {','.join(need)})")
    rows = _rows(path, reader, header)
    return meta, header, rows


def read_curve(path):
    """(meta, rows) of a `gallop continue --vary2 ... --follow fold|flip` CSV:
    value,value2,phase,... with meta's vary / vary2 / follow from its `# vary=` line."""
    meta, reader, header = _open_table(path)
    if header[:2] != ["value", "value2"] or "vary2" not in meta:
        raise InputError(f"{path}: not a gallop continue curve CSV (header value,value2,... and a # vary=... vary2= line)")
    rows = _rows(path, reader, header)
    return meta, rows


def read_branch(path):
    """(meta, rows) of a `gallop continue --out` branch CSV (value,phase,velocity,...,foot
    [,phase_k,velocity_k,pitch_k,pitch_rate_k,foot_k for k = 1 .. Pmax - 1]); each row also
    gets "points": its orbit's P section points in order, dicts of floats phase, velocity,
    pitch, pitch_rate and an int foot (point 0 from phase,velocity,pitch,pitch_rate,foot)."""
    meta, reader, header = _open_table(path)
    if header[:3] != ["value", "phase", "velocity"] or "P" not in header or "foot" not in header:
        raise InputError(f"{path}: not a gallop continue branch CSV (header value,phase,velocity,...,P,K,...,foot)")
    rows = []
    for n, fields in enumerate(reader, start=2):
        if len(fields) != len(header):
            raise InputError(f"{path}: line {n}: {len(fields)} fields, header has {len(header)}")
        r = dict(zip(header, fields))
        suffixes = [""] + [f"_{k}" for k in range(1, int(r["P"]))]
        r["points"] = []
        for sfx in suffixes:
            if f"phase{sfx}" not in r or r[f"phase{sfx}"] == "":
                raise InputError(f"{path}: line {n}: P = {r['P']} but no phase{sfx}")
            r["points"].append({k: float(r[f"{k}{sfx}"]) for k in ("phase", "velocity", "pitch", "pitch_rate")})
            r["points"][-1]["foot"] = int(r[f"foot{sfx}"])
        rows.append(r)
    return meta, rows


def to_float(text):
    """CSV number -> float (empty: NaN; 'inf', '-inf' as Python reads them)."""
    if text is None or text == "":
        return math.nan
    return float(text)


def is_log_spaced(values):
    """True when sorted distinct positive values have a constant ratio (>= 3 of them)
    and not a constant difference."""
    v = sorted(set(values))
    if len(v) < 3 or v[0] <= 0:
        return False
    ratios = [b / a for a, b in zip(v, v[1:])]
    diffs = [b - a for a, b in zip(v, v[1:])]
    const_ratio = max(ratios) - min(ratios) <= 1e-6 * max(ratios)
    const_diff = max(diffs) - min(diffs) <= 1e-6 * max(abs(d) for d in diffs)
    return const_ratio and not const_diff


def shown_class(r):
    """The class a map colours: periodic split by whether a foot sticks on the orbit
    (the `sticks` column of CSV format 3; older files: never)."""
    if r["class"] == "periodic" and r.get("sticks") == "true":
        return "periodic, sticks"
    return r["class"]


def class_fractions(rows, shown=False):
    """{class: fraction} in order of frequency (shown: the classes a map colours)."""
    counts = {}
    for r in rows:
        c = shown_class(r) if shown else r["class"]
        counts[c] = counts.get(c, 0) + 1
    n = max(1, len(rows))
    return {k: c / n for k, c in sorted(counts.items(), key=lambda kv: -kv[1])}
