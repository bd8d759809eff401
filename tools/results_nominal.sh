#!/usr/bin/env bash
# Regenerate results/nominal/: the thesis' nominal crawler (model.md s.1: 30 V at mode 1,
# zeta = 0.001, feet at 8.0 and 23.1 mm) released at rest from init.height = 13.75 um,
# at e = 0.3, 0.6, 0.9, heave-only and heave + pitch (6 runs), each with
#     gallop simulate --set model.pitch=P --set contact.restitution=E --set init.height=13.75e-6
#                     --transient 2000 --impacts 2000 --json --section ...
# Writes, per run NAME = heave_e0.3 ... pitch_e0.9:
#     NAME.json          the simulate summary (class, P, K, Lyapunov, max height, run_end)
#     NAME_section.csv   the kept impact map (2000 points)
#     NAME.png           its plot (tools/plot section)
# and modes.json (gallop modes --json), sections.png (the six panels), summary.csv (one
# row per run) and, for the heave-only runs, NAME_lyapunov_check.json (the exponent
# recomputed from the section alone by tools/lyapunov_check.py).
#
#   tools/results_nominal.sh            (about 15 s on one core)
# Environment: GALLOP the binary (default: build/gallop of this checkout);
#              TRANSIENT, IMPACTS (default 2000 each).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
gallop="${GALLOP:-$root/build/gallop}"
transient="${TRANSIENT:-2000}"
impacts="${IMPACTS:-2000}"
out="$root/results/nominal"
if [ ! -x "$gallop" ]; then
  echo "results_nominal: $gallop: not an executable (build first, or set GALLOP)" >&2
  exit 2
fi
# Debian's interpreter has matplotlib and numpy; the helper scripts need only the stdlib.
py=python3
[ -x /usr/bin/python3 ] && py=/usr/bin/python3
mkdir -p "$out"
"$gallop" modes --json >"$out/modes.json"
csvs=() titles=()
for body in heave pitch; do
  pitch=false
  [ $body = pitch ] && pitch=true
  for e in 0.3 0.6 0.9; do
    name="${body}_e$e"
    echo "results_nominal: $name" >&2
    "$gallop" simulate --set model.pitch=$pitch --set contact.restitution=$e --set init.height=13.75e-6 \
      --transient "$transient" --impacts "$impacts" --json --section "$out/${name}_section.csv" >"$out/$name.json"
    "$root/tools/plot" section "$out/${name}_section.csv" --out "$out/$name.png" \
      --title "nominal crawler, $body, e = $e"
    csvs+=("$out/${name}_section.csv")
    titles+=(--title "$body, e = $e")
    if [ $body = heave ]; then
      "$py" "$root/tools/lyapunov_check.py" "$out/${name}_section.csv" "$out/modes.json" "$e" \
        >"$out/${name}_lyapunov_check.json"
    fi
  done
done
"$root/tools/plot" section "${csvs[@]}" "${titles[@]}" --columns 3 --out "$out/sections.png"
# One summary row per run.
"$py" - "$out" "$impacts" <<'EOF'
import json, os, sys
out, impacts = sys.argv[1], int(sys.argv[2])
# class: out_of_model for a pitch run past the small-angle bound; equations_class: what
# the small-angle equations did there (the Lyapunov and Floquet columns are of it).
cols = ["run", "model_pitch", "restitution", "class", "equations_class", "period", "cycles", "kept", "run_end", "complete",
        "lyapunov_per_impact", "lyapunov_error", "lyapunov_per_period", "lyapunov_spectrum", "lyapunov_check_exact",
        "lyapunov_check_bouncing_ball", "max_height_m", "simulated_s", "impacts_total", "floquet_modulus_max",
        "max_pitch_rad", "max_pitch_run_rad", "small_angle_limit_rad"]
rows = []
for body in ("heave", "pitch"):
    for e in ("0.3", "0.6", "0.9"):
        name = f"{body}_e{e}"
        j = json.load(open(os.path.join(out, name + ".json")))
        chk = {}
        p = os.path.join(out, name + "_lyapunov_check.json")
        if os.path.exists(p):
            chk = json.load(open(p))
        fmt = lambda v: "" if v is None else (f"{v:.6g}" if isinstance(v, float) else str(v))
        rows.append([name, "true" if body == "pitch" else "false", e, j["class"], j["equations"]["class"],
                     j["period"], j["cycles"], j["kept"],
                     j.get("run_end", ""), "yes" if j["kept"] == impacts else "no", fmt(j["lyapunov"]),
                     fmt(j["lyapunov_error"]), fmt(j["lyapunov_per_period"]),
                     " ".join(fmt(x) for x in j["lyapunov_spectrum"]), fmt(chk.get("exact")),
                     fmt(chk.get("bouncing_ball")), fmt(j["max_height_m"]), fmt(j["simulated_s"]), j["impacts"],
                     fmt(j["floquet_modulus_max"]), fmt(j["max_pitch_rad"]), fmt(j["max_pitch_run_rad"]),
                     fmt(j["small_angle_limit_rad"])])
with open(os.path.join(out, "summary.csv"), "w") as f:
    f.write(",".join(cols) + "\n")
    for r in rows:
        f.write(",".join(str(x) for x in r) + "\n")
EOF
echo "results_nominal: wrote $out" >&2
