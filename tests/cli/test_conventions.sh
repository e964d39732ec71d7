#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# test_conventions.sh: the program's conventions (README, "Commands"): --version, --help,
# help COMMAND, usage errors (exit 2), and geometry --json (one JSON object on stdout with the
# paper's values)
# usage: bash test_conventions.sh GEARDYN_BINARY SOURCE_DIR
set -u
G=${1:?usage: test_conventions.sh GEARDYN_BINARY SOURCE_DIR}
SRC=${2:?usage: test_conventions.sh GEARDYN_BINARY SOURCE_DIR}
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
. "$(dirname "${BASH_SOURCE[0]}")/lib.sh"

# check NAME WANT_RC ARGS...: run, compare the exit status
check_rc() {
  local name=$1 want=$2
  shift 2
  "$G" "$@" >"$TMP/out" 2>"$TMP/err"
  local rc=$?
  if [ "$rc" -eq "$want" ]; then ok; else bad "$name: exit $rc, want $want: $(head -c 300 "$TMP/err")"; fi
}

# --version: "geardyn X.Y.Z" on stdout
check_rc "--version" 0 --version
grep -qxE 'geardyn [0-9]+\.[0-9]+\.[0-9]+' "$TMP/out" && ok || bad "--version printed '$(cat "$TMP/out")'"

# --help: every command of the synopsis listed on stdout
check_rc "--help" 0 --help
for cmd in geometry stiffness modes simulate analyze report sweep; do
  grep -qE "^  $cmd " "$TMP/out" && ok || bad "--help does not list $cmd"
done

# help COMMAND for every command: its usage line on stdout
for cmd in geometry stiffness modes simulate analyze report sweep; do
  check_rc "help $cmd" 0 help "$cmd"
  grep -q "^usage: geardyn $cmd" "$TMP/out" && ok || bad "help $cmd has no usage line"
done
check_rc "geometry --help" 0 geometry --help
grep -q "^usage: geardyn geometry" "$TMP/out" && ok || bad "geometry --help has no usage line"

# usage errors: exit 2, a geardyn: message on stderr, nothing on stdout
check_rc "no command" 2
check_rc "unknown command" 2 frobnicate
grep -q "^geardyn: unknown command 'frobnicate'" "$TMP/err" && ok || bad "unknown command message: $(cat "$TMP/err")"
[ ! -s "$TMP/out" ] && ok || bad "unknown command wrote to stdout"
check_rc "help of an unknown command" 2 help frobnicate
# an option's value that is itself a long option ("-o --force"): refused, not taken as a
# directory named "--force"; --output=--force still names one
(cd "$TMP" && "$G" simulate --set solver.duration=0.001 -o --force >/dev/null 2>"$TMP/err")
[ $? -eq 2 ] && ok || bad "-o --force: not refused with exit 2"
grep -q "^geardyn: simulate: -o needs a value, got the option --force" "$TMP/err" && ok ||
  bad "-o --force message: $(cat "$TMP/err")"
[ ! -e "$TMP/--force" ] && ok || bad "-o --force created a directory named --force"
check_rc "sweep --param --values" 2 sweep --param --values 1:2:3 -o "$TMP/sw"
(cd "$TMP" && "$G" simulate --set solver.duration=0.001 --output=--dash --quiet >/dev/null 2>&1)
[ -f "$TMP/--dash/summary.json" ] && ok || bad "--output=--dash did not write into ./--dash"

# geometry --json: exactly one JSON object on stdout, with the paper's values
# (doc/mesh-stiffness.md §6, printed to 6 significant figures: compared to half a unit of the
# last digit)
check_rc "geometry --json" 0 geometry --json
python3 - "$TMP/out" <<'PY' && ok || bad "geometry --json content"
import json, sys
g = json.load(open(sys.argv[1]))
want = {"transverse_contact_ratio": (1.59049, 5e-6), "overlap_ratio": (1.17692, 5e-6),
        "total_contact_ratio": (2.76742, 5e-6), "mesh_frequency_hz": (1350, 1e-9),
        "transverse_pressure_angle_deg": (20.64690, 5e-6), "base_helix_angle_deg": (14.07610, 5e-6),
        "center_distance_m": (0.271760, 5e-7), "line_of_action_length_m": (0.0958247, 5e-8),
        "path_of_contact_m": (0.0338848, 5e-8), "transverse_module_m": (0.00724693, 5e-9)}
bad = [k for k, (v, tol) in want.items() if abs(g[k] - v) > tol]
bad += [k for k, v in (("reference_radius_m", 0.1956672), ("base_radius_m", 0.1830997))
        if abs(g["gear1"][k] - v) > 5e-8]
if abs(g["gear2"]["virtual_teeth"] - 23.108) > 5e-4: bad.append("gear2.virtual_teeth")
if g["gear1"]["mass_kg"] != 88.0934: bad.append("gear1.mass_kg")
if g["gear2"]["undercut"] is not False: bad.append("gear2.undercut")
if bad:
    print("wrong:", bad, file=sys.stderr)
    sys.exit(1)
PY

# --json follows --set and a case file; the table names the same quantities
check_rc "geometry --set --json" 0 geometry "$SRC/examples/cobem2023-backlash.yaml" --set pair.helix_angle_deg=0 --json
python3 -c 'import json,sys; g=json.load(open(sys.argv[1])); sys.exit(0 if g["overlap_ratio"] == 0 and g["case"].endswith("cobem2023-backlash.yaml") else 1)' "$TMP/out" && ok || bad "--set pair.helix_angle_deg=0 not applied"
check_rc "geometry table" 0 geometry
grep -qE '^  transverse_contact_ratio +1\.5904' "$TMP/out" && ok || bad "table lacks transverse_contact_ratio"
[ ! -s "$TMP/err" ] && ok || bad "geometry wrote to stderr: $(cat "$TMP/err")"

# the examples load to the built-in default: the same JSON but for the case name
"$G" geometry --json | grep -v '"case"' >"$TMP/a"
"$G" geometry "$SRC/examples/cobem2023.yaml" --json | grep -v '"case"' >"$TMP/b"
cmp -s "$TMP/a" "$TMP/b" && ok || bad "examples/cobem2023.yaml differs from the built-in default"

# "--set KEY VALUE" (no '='): refused with the form meant, before VALUE is taken for a CASE
check_rc "--set without =" 2 simulate --set drive.floating_torque 0 -o "$TMP/noeq"
grep -q '^geardyn: simulate: --set: "drive.floating_torque": expected section.key=value, e.g. drive.floating_torque=0$' "$TMP/err" && ok || bad "--set without =: message: $(cat "$TMP/err")"
[ ! -e "$TMP/noeq" ] && ok || bad "--set without =: OUTDIR created"
check_rc "--set without =, negative value" 2 simulate --set load.hysteresis_ratio -0.01 -o "$TMP/noeq"
grep -q 'expected section.key=value, e.g. load.hysteresis_ratio=-0.01$' "$TMP/err" && ok || bad "--set without =, negative: message: $(cat "$TMP/err")"

echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
