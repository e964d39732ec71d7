#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# test_report.sh: geardyn report on a short real run: figures, index.html, refusals
# usage: bash test_report.sh GEARDYN_BINARY SOURCE_DIR
set -u
gd="$1"
src="$2"
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
# under LeakSanitizer: the font caches fontconfig and pango keep for PLplot's cairo text
# are never freed by design, nor what libltdl keeps of the drivers PLplot loads again after
# each plend() (a run and a sweep reported together); they are not geardyn's leaks
# (plus the shared tests/lsan.supp: a later suppressions= replaces an earlier one)
{ cat "$src/tests/lsan.supp" 2>/dev/null
  printf 'leak:libfontconfig.so\nleak:libpango\nleak:libcairo\nleak:libglib\nleak:libgobject\nleak:libharfbuzz\nleak:libltdl.so\n'
} > "$work/lsan.supp"
export LSAN_OPTIONS="${LSAN_OPTIONS:+$LSAN_OPTIONS:}suppressions=$work/lsan.supp:print_suppressions=0"
passed=0
failed=0
check() { # check "what" command...
  local what="$1"
  shift
  if "$@"; then
    passed=$((passed + 1))
  else
    failed=$((failed + 1))
    echo "FAIL: $what" >&2
  fi
}

# a 0.3 s run of the paper's case (steady state from 0.15 s: about 25 drive periods and
# more than one revolution of gear 1, so that every figure but Lyapunov's has data)
run="$work/runs/cobem2023"
mkdir -p "$work/runs"
if ! "$gd" simulate "$src/examples/cobem2023.yaml" --set solver.duration=0.3 --set output.format=csv \
    -o "$run" --force --quiet > "$work/sim.out" 2> "$work/sim.err"; then
  cat "$work/sim.err" >&2
  echo "FAIL: geardyn simulate did not produce the test's OUTDIR" >&2
  echo "0 passed, 1 failed"
  exit 1
fi

# the report, with the paper's values
"$gd" report "$run" -o "$work/rep" --paper-values "$src/examples/paper-values.json" \
  > "$work/rep.out" 2> "$work/rep.err"
status=$?
check "report exits 0 (got $status: $(head -c 400 "$work/rep.err"))" test "$status" -eq 0
check "report prints the page's path" grep -qx "$work/rep/index.html" "$work/rep.out"
index="$work/rep/index.html"
check "index.html written" test -s "$index"

# every figure: a PNG (magic bytes, > 10 kB) and an SVG beside it, referenced by the page
figdir="$work/rep/figures/cobem2023"
for name in overview steady_zoom phase_y1 phase_z1 phase_thx1 phase_y2 phase_z2 phase_thx2 \
            spectrum order_spectrum mesh_stiffness; do
  png="$figdir/$name.png"
  svg="$figdir/$name.svg"
  check "$name.png exists" test -f "$png"
  magic="$(head -c 8 "$png" 2>/dev/null | od -An -tx1 | tr -d ' \n')"
  check "$name.png has the PNG signature" test "$magic" = "89504e470d0a1a0a"
  size=$(stat -c %s "$png" 2>/dev/null || echo 0)
  check "$name.png is larger than 10 kB ($size bytes)" test "$size" -gt 10240
  check "$name.svg is an SVG" grep -q "<svg" "$svg"
  check "index.html shows $name.png" grep -q "figures/cobem2023/$name.png" "$index"
  check "index.html links $name.svg" grep -q "figures/cobem2023/$name.svg" "$index"
done
# no PNG in the figure directory that the page does not show
for png in "$figdir"/*.png; do
  check "index.html references $(basename "$png")" grep -q "figures/cobem2023/$(basename "$png")" "$index"
done
# the page: self-contained, the summary and the paper's values beside geardyn's
check "no script in the page" bash -c "! grep -qi '<script' '$index'"
check "no external resource" bash -c "! grep -Eqi '(src|href)=\"(https?:)?//' '$index'"
check "summary table present" grep -q "Summary (summary.json)" "$index"
check "paper value of y1 shown" grep -q "−1.08 … −0.88 µm" "$index"
check "paper comparison table present" grep -q "Paper vs geardyn" "$index"

# default report directory: the OUTDIR itself
"$gd" report "$run" > /dev/null 2> "$work/rep2.err"
check "report into the OUTDIR exits 0" test $? -eq 0
check "index.html in the OUTDIR" test -s "$run/index.html"

# refusals before any work: exit 2 with a message naming the problem
"$gd" report "$work/missing" -o "$work/rep3" > /dev/null 2> "$work/err1"
check "missing OUTDIR exits 2" test $? -eq 2
check "missing OUTDIR is named" grep -q "missing" "$work/err1"
check "nothing written for a refused run" test ! -e "$work/rep3"
mkdir -p "$work/nosummary"
"$gd" report "$work/nosummary" > /dev/null 2> "$work/err2"
check "OUTDIR without summary.json exits 2" test $? -eq 2
check "the message names summary.json" grep -q "summary.json" "$work/err2"
"$gd" report > /dev/null 2> "$work/err3"
check "no OUTDIR exits 2" test $? -eq 2
"$gd" report "$run" --bogus > /dev/null 2> "$work/err4"
check "unknown option exits 2" test $? -eq 2

# with analysis.json (geardyn analyze): its running Lyapunov estimate becomes a figure
"$gd" analyze "$run" > /dev/null 2> "$work/an.err"
check "analyze exits 0 ($(head -c 300 "$work/an.err"))" test $? -eq 0
check "analysis.json carries the running estimate" python3 -c '
import json, sys
ly = json.load(open(sys.argv[1]))["lyapunov"]
t, e = ly["running"]["t_s"], ly["running"]["estimate"]
ok = 4 <= len(t) == len(e) <= 500 and all(a < b for a, b in zip(t, t[1:]))
ok = ok and abs(e[-1] - ly["running_final"]) <= 1e-12 * abs(ly["running_final"])
sys.exit(0 if ok else 1)' "$run/analysis.json"
"$gd" report "$run" -o "$work/rep4" > /dev/null 2> "$work/rep4.err"
check "report with analysis.json exits 0" test $? -eq 0
check "lyapunov.png drawn" test -s "$work/rep4/figures/cobem2023/lyapunov.png"
check "index.html shows lyapunov.png" grep -q "figures/cobem2023/lyapunov.png" "$work/rep4/index.html"

# runs and a sweep in one report (as scripts/main-job.sh does): the cases' page links the
# sweep's page (written into SWEEPDIR), which links back; every link resolves to a file
"$gd" sweep "$src/examples/cobem2023-backlash.yaml" --set solver.duration=0.05 \
  --param mesh.stiffness_scale --values 0.04:0.12:3 --no-lyapunov \
  -o "$work/res/sweep k" --quiet > /dev/null 2> "$work/sw.err"
check "sweep for the linked report exits 0 ($(head -c 300 "$work/sw.err"))" test $? -eq 0
"$gd" report "$run" "$work/res/sweep k" -o "$work/res" > "$work/mix.out" 2> "$work/mix.err"
check "report of runs and a sweep exits 0 ($(head -c 300 "$work/mix.err"))" test $? -eq 0
check "it prints both pages" bash -c "grep -qx '$work/res/index.html' '$work/mix.out' && grep -qx '$work/res/sweep k/index.html' '$work/mix.out'"
check "the sweep page is drawn" test -s "$work/res/sweep k/bifurcation.png"
links() { # links PAGE: the local href targets of PAGE that exist, one a line (else MISSING)
  python3 - "$1" <<'PY'
import html.parser, os, sys, urllib.parse
page = sys.argv[1]
class P(html.parser.HTMLParser):
    def handle_starttag(self, tag, attrs):
        for k, v in attrs:
            if tag == "a" and k == "href" and not v.startswith("#"):
                t = os.path.normpath(os.path.join(os.path.dirname(page), urllib.parse.unquote(v)))
                print(t if os.path.isfile(t) else "MISSING " + t)
P().feed(open(page, encoding="utf-8").read())
PY
}
links "$work/res/index.html" > "$work/links1"
links "$work/res/sweep k/index.html" > "$work/links2"
check "the cases' page links the sweep's page" grep -qx "$work/res/sweep k/index.html" "$work/links1"
check "the sweep's page links back" grep -qx "$work/res/index.html" "$work/links2"
check "no link of either page is broken" bash -c "! grep -q MISSING '$work/links1' '$work/links2'"
# the link is relative: the pages still link each other once moved together
mv "$work/res" "$work/res-moved"
links "$work/res-moved/index.html" > "$work/links3"
links "$work/res-moved/sweep k/index.html" >> "$work/links3"
check "links still resolve after a move" bash -c "[ \$(grep -c . '$work/links3') -ge 2 ] && ! grep -q MISSING '$work/links3'"
mv "$work/res-moved" "$work/res"
# the sweep's own directory cannot also be the cases' REPORTDIR; an unfinished sweep is refused
"$gd" report "$run" "$work/res/sweep k" -o "$work/res/sweep k" > /dev/null 2> "$work/err5"
check "REPORTDIR = SWEEPDIR exits 2" test $? -eq 2
mkdir -p "$work/half" && cp "$work/res/sweep k/sweep.yaml" "$work/half/"
"$gd" report "$run" "$work/half" -o "$work/rep6" > /dev/null 2> "$work/err6"
check "unfinished sweep beside a run exits 2" test $? -eq 2
check "unfinished sweep named" grep -q "half: not a finished sweep" "$work/err6"
check "unfinished sweep: nothing written" test ! -e "$work/rep6"
# careless lists: an OUTDIR twice (also by another spelling), the cases' page into a sweep
# directory without listing it, -o a file, a file for an OUTDIR; each exits 2, nothing written
sum_before=$(cat "$work/res/sweep k/index.html" | md5sum)
"$gd" report "$run" "$run/../cobem2023/" -o "$work/rep7" > /dev/null 2> "$work/err7"
check "an OUTDIR twice exits 2" test $? -eq 2
check "an OUTDIR twice is named" grep -q "listed twice" "$work/err7"
check "an OUTDIR twice: nothing written" test ! -e "$work/rep7"
"$gd" report "$run" -o "$work/res/sweep k" > /dev/null 2> "$work/err8"
check "REPORTDIR a sweep directory exits 2" test $? -eq 2
check "the sweep's own page is left as it was" test "$(cat "$work/res/sweep k/index.html" | md5sum)" = "$sum_before"
echo x > "$work/afile"
"$gd" report "$run" -o "$work/afile" > /dev/null 2> "$work/err9"
check "-o a file exits 2" test $? -eq 2
check "-o a file: the file is left as it was" test "$(cat "$work/afile")" = x
"$gd" report "$run/summary.json" > /dev/null 2> "$work/err10"
check "a file for an OUTDIR exits 2" test $? -eq 2
check "a file for an OUTDIR is named as not a directory" grep -q "not a directory" "$work/err10"

# a summary.json edited by hand (a key of gd_summary.h gone) or one of an earlier version
# without the sliding-mode counters: the first refused naming the key, the second reported
edited="$work/edited/cobem2023"
mkdir -p "$work/edited" && cp -r "$run" "$edited" && rm -rf "$edited/figures" "$edited/index.html"
sed -i 's/"dte_rms":/"dte_rms_renamed":/' "$edited/summary.json"
"$gd" report "$edited" -o "$work/rep11" > /dev/null 2> "$work/err11"
check "summary.json without a key exits 2" test $? -eq 2
check "the missing key is named" grep -q "summary.json: no /steady_state/mesh/dte_rms" "$work/err11"
check "summary.json without a key: nothing written" test ! -e "$work/rep11"
cp "$run/summary.json" "$edited/summary.json"
python3 -c '
import json, sys
p = sys.argv[1]
s = json.load(open(p))
del s["run"]["sliding_mode"]
del s["steady_state"]["load_torque"]["sliding_mode"]
json.dump(s, open(p, "w"), indent=1)' "$edited/summary.json"
"$gd" report "$edited" -o "$work/rep12" > /dev/null 2> "$work/err12"
check "summary.json of an earlier version (no sliding_mode) is reported" test $? -eq 0
check "... with its DTE row" grep -q "DTE rms" "$work/rep12/index.html"
# a sweep table with a column renamed: refused, the file and the column named
mkdir -p "$work/badsweep" && cp "$work/res/sweep k/sweep.yaml" "$work/res/sweep k/sweep.csv" \
  "$work/res/sweep k/poincare.csv" "$work/badsweep/"
sed -i '1s/dte_rms\[m\]/dte_rms/' "$work/badsweep/sweep.csv"
"$gd" report "$work/badsweep" > /dev/null 2> "$work/err13"
check "a sweep.csv with a column renamed exits 2" test $? -eq 2
check "the column is named" grep -q "sweep.csv:1: column .* must be dte_rms\[m\]" "$work/err13"

# the help lists every option the command takes
"$gd" help report > "$work/help"
for opt in -o --output --paper-values SWEEPDIR; do
  check "help report lists $opt" grep -q -- "$opt" "$work/help"
done
"$gd" help analyze > "$work/help"
for opt in --json --no-lyapunov; do
  check "help analyze lists $opt" grep -q -- "$opt" "$work/help"
done
"$gd" analyze "$run" --no-lyapunov --json > "$work/an2.json" 2> /dev/null
check "analyze --no-lyapunov --json: lyapunov null" python3 -c '
import json, sys
sys.exit(0 if json.load(open(sys.argv[1]))["lyapunov"] is None else 1)' "$work/an2.json"

echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
