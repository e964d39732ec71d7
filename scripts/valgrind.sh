#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# valgrind.sh: valgrind memcheck over the fast unit tests and short geardyn runs; ends "N passed, N failed"
# usage: bash scripts/valgrind.sh BUILD_DIR
#   BUILD_DIR is a configured and built tree (RelWithDebInfo is fine; not a sanitizer build,
#   whose shadow memory valgrind cannot run). Definite leaks and every memory error fail a run;
#   tests/valgrind.supp silences only third-party initialisation noise, each entry commented.
set -u
B=${1:?usage: valgrind.sh BUILD_DIR}
SRC=$(cd "$(dirname "$0")/.." && pwd)
G=$B/geardyn
command -v valgrind >/dev/null || { echo "valgrind is not installed (apt-get install valgrind)"; exit 1; }
[ -x "$G" ] || { echo "no geardyn program in $B"; exit 1; }
T=$(mktemp -d /tmp/gd_valgrind_XXXXXX)
trap 'rm -rf "$T"' EXIT
pass=0
fail=0

VG=(valgrind --tool=memcheck --leak-check=full --errors-for-leak-kinds=definite
    --show-leak-kinds=definite --error-exitcode=99 --num-callers=30
    --suppressions="$SRC/tests/valgrind.supp" --gen-suppressions=all)

# the unit tests that finish in under 2 s natively (RelWithDebInfo, 2-core machine; measured
# with ctest -L unit): test_run (2.6 s) and test_sweep (2.8 s) are left out, they would take
# minutes under memcheck's ~30x slow-down
FAST_TESTS=(test_case test_geometry test_iso6336 test_lyapunov test_mesh test_model test_modes
            test_newmark test_pem test_regime test_series test_spectrum test_status test_zero_one
            test_crosscheck test_prefault)

# run NAME COMMAND...: passes when valgrind reports no error and the program's own status is 0
run() {
  local name=$1
  shift
  local t0=$SECONDS
  "${VG[@]}" --log-file="$T/$name.vg" "$@" >"$T/$name.out" 2>&1
  local rc=$?
  local errs leaks
  errs=$(sed -n 's/.*ERROR SUMMARY: \([0-9]*\) errors.*/\1/p' "$T/$name.vg" | tail -n 1)
  leaks=$(sed -n 's/.*definitely lost: \([0-9,]*\) bytes.*/\1/p' "$T/$name.vg" | tail -n 1)
  printf '%-28s exit %3d  errors %s  definitely lost %s bytes  (%d s)\n' "$name" "$rc" \
    "${errs:-?}" "${leaks:-0}" $((SECONDS - t0))
  if [ "$rc" -eq 0 ]; then
    pass=$((pass + 1))
  else
    fail=$((fail + 1))
    echo "FAIL: $name (exit $rc; valgrind log follows)" >&2
    grep -E '^==[0-9]+== (Invalid|Conditional|Use of|Syscall|Mismatched|Source|Argument|   (at|by) )|definitely lost' \
      "$T/$name.vg" | head -n 40 >&2
    [ "$rc" -ne 99 ] && tail -n 5 "$T/$name.out" >&2
  fi
}

start=$SECONDS
for t in "${FAST_TESTS[@]}"; do
  if [ -x "$B/tests/$t" ]; then run "$t" "$B/tests/$t"; else echo "FAIL: $B/tests/$t missing" >&2; fail=$((fail + 1)); fi
done

# the program: stiffness (table + ISO 6336 + CSV writer), geometry, modes, a short simulate in
# both output formats (HDF5 and CSV writers, Poincaré, summary), analyze (0.02 s: its window
# must hold a drive period of 5.9 ms) and a refusal path
run geardyn_geometry "$G" geometry --json
run geardyn_stiffness "$G" stiffness --json -o "$T/k.csv"
run geardyn_modes "$G" modes --json
run geardyn_simulate_h5 "$G" simulate --set solver.duration=0.02 --set pair.backlash=2e-6 -o "$T/s5" --quiet
run geardyn_simulate_csv "$G" simulate --set solver.duration=0.01 --set output.format=csv -o "$T/sc" --quiet
run geardyn_analyze "$G" analyze "$T/s5" --no-lyapunov --json
# a refused case (exit 2 expected): valgrind must still see no error
"${VG[@]}" --log-file="$T/refusal.vg" "$G" geometry "$SRC/tests/cli/catalogue/two_documents.yaml" \
  >/dev/null 2>&1
rc=$?
if [ "$rc" -eq 2 ]; then pass=$((pass + 1)); echo "geardyn_refusal              exit   2 (as it should)";
else fail=$((fail + 1)); echo "FAIL: geardyn_refusal: exit $rc (99 = valgrind error)" >&2; fi

echo "valgrind: $((SECONDS - start)) s"
echo "$pass passed, $fail failed"
[ "$fail" -eq 0 ]
