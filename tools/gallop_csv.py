"""Reading gallop's CSV outputs without pandas (Debian's python3 has numpy and
matplotlib only). Used by tools/plot_map.py, tools/plot_orbit.py and
tools/summarize_sweep.py.

A sweep CSV (see the header comment of studies/quickstart.toml) is
    # gallop sweep format=2 points=T shard=K/N fingerprint=HEX
    # version=V / # study=FILE fingerprint=HEX / # fixed: K=V ... / # run: ...
    index,<axis keys...>,class,period,cycles,lyapunov,...
    rows in grid order (a shard holds every N-th point).
Columns are read by name, so format 1 files (no out_of_model class, no
max_pitch_run_rad column) read as well.
"""
import csv
import math
import sys

# Units of the design keys (as `gallop params` prints them), for axis labels.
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

# Plain-words names shown before the key in axis labels.
NAMES = {
    "table.gamma": "table acceleration Gamma",
    "contact.restitution": "restitution e",
    "drive.voltage": "drive voltage",
    "stator.length": "stator length",
    "damping.zeta": "modal damping",
    "init.height": "release height",
}

RESULT_COLUMNS_START = "class"


class InputError(Exception):
    """A file that is not what the script expects: one line for stderr, exit 2."""


def fail(prog, message):
    print(f"{prog}: {message}", file=sys.stderr)
    sys.exit(2)


def label(key, unit=None, component=None):
    """Axis label: 'name (key) [unit]'."""
    unit = UNITS.get(key) if unit is None else unit
    name = NAMES.get(key)
    text = key if component is None else f"{key}[{component}]"
    if name:
        text = f"{name} ({text})"
    if unit and unit != "-":
        text += f" [{unit}]"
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


def save_figure(fig, path, dpi, prog):
    """Write a matplotlib figure, or fail with one line naming the file."""
    try:
        fig.savefig(path, dpi=dpi)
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
    comments, body = _split_lines(path)
    meta = parse_provenance(comments)
    if not body:
        raise InputError(f"{path}: empty (no header line)")
    reader = csv.reader(body)
    header = next(reader)
    need = ["value", "class", "period", "cycles", "phase", "velocity", "foot"]
    missing = [c for c in need if c not in header]
    if missing:
        raise InputError(f"{path}: header lacks column(s) {','.join(missing)} (expected {','.join(need)})")
    rows = []
    for n, fields in enumerate(reader, start=2):
        if len(fields) != len(header):
            raise InputError(f"{path}: line {n}: {len(fields)} fields, header has {len(header)}")
        rows.append(dict(zip(header, fields)))
    return meta, header, rows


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


def class_fractions(rows):
    """{class: fraction} in order of frequency."""
    counts = {}
    for r in rows:
        counts[r["class"]] = counts.get(r["class"], 0) + 1
    n = max(1, len(rows))
    return {k: c / n for k, c in sorted(counts.items(), key=lambda kv: -kv[1])}
