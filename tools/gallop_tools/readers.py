"""Readers of gallop's CSV outputs: through pandas (`pd.read_csv(path, comment="#")`,
Debian's python3-pandas, which tools/setup.sh installs) where it is installed, else the
standard library's csv, with the same rows and the same errors. Every gallop CSV is `#`
provenance lines, then a header line, then rows; columns are read by name, so older
formats (fewer columns) read as well, and a sweep CSV of format 7 or older gets format
8's names for its renamed columns (FORMAT_7_RENAMES, the one table of them).

    read_sweep    `gallop sweep` / `gallop merge`: index,<axis keys...>,class,...
    read_orbit    `gallop orbit --out`: value,class,period,cycles,phase,velocity,foot
    read_section  `gallop simulate --section`: cycle,phase,velocity,foot,kind (typed)
    read_curve    `gallop continue --vary2 ... --follow fold|flip`: value,value2,...
    read_branch   `gallop continue --out`: value,phase,velocity,...,P,K,...,foot
    read_basins   `gallop basins --out`: a census, a --vary fraction table or a sweep
    read_table    any of them (or results/nominal/summary.csv): header and rows
Each returns the provenance (`parse_provenance`) first. A file that is not what the
reader expects raises InputError with one line naming the file (and the line).
"""
import csv
import math
import sys

try:
    import pandas as pd
except ImportError:  # the standard library's csv reads the same rows
    pd = None

RESULT_COLUMNS_START = "class"  # a sweep's axis keys sit between index and class

# Sweep CSV columns renamed in format 8 to their `simulate --json` keys: old name ->
# (new name, per foot). A per-foot column's fields carry _0, _1 after the name
# (contact_force_mean_0 -> contact_force_mean_n_0). The readers give a sweep CSV of
# format 7 or older (first line `# gallop sweep format=N`, N < 8) the new names, so
# every tool reads one set of names; kept for a release while results/ is regenerated.
FORMAT_7_RENAMES = {
    "floquet_modulus": ("floquet_modulus_max", False),
    "contact_force_mean": ("contact_force_mean_n", True),
    "contact_force_peak": ("contact_force_peak_n", True),
    "mean_indentation": ("mean_indentation_m", True),
    "window_transient": ("window_transient_points", False),
    "window_kept": ("window_kept_points", False),
    "outside_validity": ("rigid_outside", False),
}
RENAMED_IN_FORMAT = 8


def renamed_field(name):
    """A format-7 (or older) sweep CSV field's name in format 8 (itself when not renamed)."""
    if name in FORMAT_7_RENAMES and not FORMAT_7_RENAMES[name][1]:
        return FORMAT_7_RENAMES[name][0]
    stem, sep, foot = name.rpartition("_")
    if sep and foot.isdigit() and FORMAT_7_RENAMES.get(stem, ("", False))[1]:
        return f"{FORMAT_7_RENAMES[stem][0]}_{foot}"
    return name


def _old_sweep_format(comments):
    """True for a sweep CSV written before the format-8 names (see FORMAT_7_RENAMES)."""
    if not comments or not comments[0].startswith("# gallop sweep "):
        return False
    fmt = parse_first_line(comments[0]).get("format", "")
    return fmt.isdigit() and int(fmt) < RENAMED_IN_FORMAT


class InputError(Exception):
    """A file that is not what the caller expects: one line for stderr, exit 2."""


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
    run, basins) give name -> text; `# gallop WHAT version=V` gives made_by=WHAT too."""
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


def split_lines(path):
    """(comment lines, non-empty data lines, the file's line number of each data line)."""
    try:
        with open(path, newline="") as f:
            lines = f.read().splitlines()
    except OSError as e:
        raise InputError(f"{path}: cannot read ({e.strerror})")
    comments = [line for line in lines if line.startswith("#")]
    data = [(n, line) for n, line in enumerate(lines, start=1) if not line.startswith("#") and line.strip()]
    return comments, [line for _, line in data], [n for n, _ in data]


def _rows(path, body, numbers, comments=()):
    """The header of data lines `body` and the rows after it as dicts of strings; a row of
    another width names its line of the file. Rows come from pandas when it is installed
    (not for a file with '#' inside a data line, where `comment="#"` would cut the row).
    An older sweep CSV's renamed columns (FORMAT_7_RENAMES) come under their new names."""
    header, rows = _raw_rows(path, body, numbers)
    if not _old_sweep_format(comments):
        return header, rows
    new = [renamed_field(h) for h in header]
    if new == header:
        return header, rows
    return new, [dict(zip(new, r.values())) for r in rows]


def _raw_rows(path, body, numbers):
    """_rows without the renames: the file's own header and rows."""
    reader = csv.reader(body)
    header = next(reader)
    widths = [(n, len(fields)) for n, fields in zip(numbers[1:], reader)]
    for n, width in widths:
        if width != len(header):
            raise InputError(f"{path}: line {n}: {width} fields, header has {len(header)}")
    if pd is not None and not any("#" in line for line in body):
        try:
            table = pd.read_csv(path, comment="#", dtype=str, keep_default_na=False, index_col=False)
        except (ValueError, OSError, pd.errors.ParserError):
            table = None
        if table is not None and list(table.columns) == header and len(table) == len(widths):
            return header, table.to_dict("records")
    return header, [dict(zip(header, fields)) for fields in csv.reader(body[1:])]


def read_table(path, need=()):
    """(meta, header, rows) of a CSV whose first non-`#` line is its header; rows are dicts
    of strings. `need`: columns the header must have."""
    return _table(path, need)[:3]


def _table(path, need=()):
    """read_table's (meta, header, rows) and each row's line number in the file."""
    comments, body, numbers = split_lines(path)
    if not body:
        raise InputError(f"{path}: empty (no header line)")
    header = next(csv.reader(body[:1]))
    if _old_sweep_format(comments):
        header = [renamed_field(h) for h in header]
    missing = [c for c in need if c not in header]
    if missing:
        raise InputError(f"{path}: header lacks column(s) {','.join(missing)} (expected {','.join(need)})")
    return (parse_provenance(comments),) + _rows(path, body, numbers, comments) + (numbers[1:],)


def read_sweep(path):
    """(meta, axis_keys, rows) of a sweep CSV; rows are dicts of strings. meta has the
    first line's fields (format, points, shard, fingerprint) and the provenance."""
    comments, body, numbers = split_lines(path)
    meta = parse_first_line(comments[0]) if comments else {}
    for k, v in parse_provenance(comments[1:]).items():  # version, study, fixed, run
        meta.setdefault(k, v)
    if not body:
        raise InputError(f"{path}: no header line (not a gallop sweep CSV)")
    header = next(csv.reader(body[:1]))
    if not header or header[0] != "index" or RESULT_COLUMNS_START not in header:
        raise InputError(f"{path}: header must start with 'index' and contain 'class' (not a gallop sweep CSV)")
    return meta, header[1:header.index(RESULT_COLUMNS_START)], _rows(path, body, numbers, comments)[1]


def read_orbit(path):
    """(meta, header, rows) of a `gallop orbit` CSV: value,class,period,cycles,phase,velocity,foot."""
    return read_table(path, need=("value", "class", "period", "cycles", "phase", "velocity", "foot"))


SECTION_COLUMNS = ("cycle", "phase", "velocity", "foot", "kind")


def read_section(path):
    """(meta, points) of a `gallop simulate --section` CSV; each point a dict with cycle
    (int, drive periods), phase (float, omega t in [0, 2 pi)), velocity (float, m/s, the
    foot's relative velocity before the event), foot (int) and kind (impact, stick, liftoff)."""
    meta, _, rows, numbers = _table(path, need=SECTION_COLUMNS)
    points = []
    for n, r in zip(numbers, rows):
        try:
            points.append({"cycle": int(r["cycle"]), "phase": float(r["phase"]), "velocity": float(r["velocity"]),
                           "foot": int(r["foot"]), "kind": r["kind"]})
        except ValueError:
            raise InputError(f"{path}: line {n}: field cycle/phase/velocity/foot is not a number")
    return meta, points


def read_curve(path):
    """(meta, rows) of a `gallop continue --vary2 ... --follow fold|flip` CSV:
    value,value2,phase,... with meta's vary / vary2 / follow from its `# vary=` line."""
    meta, header, rows = read_table(path)
    if header[:2] != ["value", "value2"] or "vary2" not in meta:
        raise InputError(f"{path}: not a gallop continue curve CSV "
                         "(header value,value2,... and a # vary=... vary2= line)")
    return meta, rows


def read_branch(path):
    """(meta, rows) of a `gallop continue --out` branch CSV (value,phase,velocity,...,foot
    [,phase_k,velocity_k,pitch_k,pitch_rate_k,foot_k for k = 1 .. Pmax - 1]); each row also
    gets "points": its orbit's P section points in order, dicts of floats phase, velocity,
    pitch, pitch_rate and an int foot (point 0 from phase,velocity,pitch,pitch_rate,foot)."""
    meta, header, rows, numbers = _table(path)
    if header[:3] != ["value", "phase", "velocity"] or "P" not in header or "foot" not in header:
        raise InputError(f"{path}: not a gallop continue branch CSV (header value,phase,velocity,...,P,K,...,foot)")
    for n, r in zip(numbers, rows):
        r["points"] = []
        for sfx in [""] + [f"_{k}" for k in range(1, int(r["P"]))]:
            if f"phase{sfx}" not in r or r[f"phase{sfx}"] == "":
                raise InputError(f"{path}: line {n}: P = {r['P']} but no phase{sfx}")
            r["points"].append({k: float(r[f"{k}{sfx}"]) for k in ("phase", "velocity", "pitch", "pitch_rate")})
            r["points"][-1]["foot"] = int(r[f"foot{sfx}"])
    return meta, rows


def read_basins(path):
    """(kind, meta, header, rows) of a `gallop basins` CSV or a sweep with a [basins] table:
    kind "fractions" (a --vary run: value,branch,class,...,fraction), "sweep" (index,...,
    periodic_fraction) or "census" (index,<release keys...>,attractor,class,...)."""
    meta, header, rows = read_table(path)
    if header[0] == "value" and "branch" in header:
        return "fractions", meta, header, rows
    if header[0] == "index" and "periodic_fraction" in header:
        return "sweep", meta, header, rows
    if header[0] == "index" and "attractor" in header:
        return "census", meta, header, rows
    raise InputError(f"{path}: not a gallop basins CSV (header {','.join(header[:3])})")


def to_float(text):
    """CSV number -> float (empty: NaN; 'inf', '-inf' as Python reads them)."""
    if text is None or text == "":
        return math.nan
    return float(text)


def columns(rows):
    """Rows (dicts of strings) as a dict of numpy columns: floats (empty: NaN) where every
    field is a number, strings elsewhere."""
    import numpy as np
    if not rows:
        raise InputError("no rows")
    cols = {}
    for k in rows[0]:
        vals = [r[k] for r in rows]
        try:
            cols[k] = np.array([to_float(v) for v in vals])
        except ValueError:
            cols[k] = np.array(vals)
    return cols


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


def write_text(path, text):
    """Write `text` to `path`, or to standard output when path is empty."""
    if path:
        with open(path, "w") as f:
            f.write(text)
    else:
        sys.stdout.write(text)


def fail(prog, message):
    """One line `PROG: MESSAGE` on stderr, exit 2 (a bad file or argument)."""
    print(f"{prog}: {message}", file=sys.stderr)
    sys.exit(2)
