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
# the literal law (chatter) for the captions' check below: the same run as the default's
# before the first load switch at 1.137 s
if ! "$gd" simulate "$src/examples/cobem2023.yaml" --set solver.duration=0.3 --set output.format=csv \
    --set load.sliding=chatter -o "$run" --force --quiet > "$work/sim.out" 2> "$work/sim.err"; then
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

# figures PAGE DIR REL NAME...: each figure a PNG (magic bytes, > 10 kB) and an SVG beside it
# in DIR, which PAGE shows as REL/NAME.png and links as REL/NAME.svg
figures() {
  local page="$1" dir="$2" rel="$3" name png magic size
  shift 3
  for name in "$@"; do
    png="$dir/$name.png"
    check "$name.png exists" test -f "$png"
    magic="$(head -c 8 "$png" 2>/dev/null | od -An -tx1 | tr -d ' \n')"
    check "$name.png has the PNG signature" test "$magic" = "89504e470d0a1a0a"
    size=$(stat -c %s "$png" 2>/dev/null || echo 0)
    check "$name.png is larger than 10 kB ($size bytes)" test "$size" -gt 10240
    check "$name.svg is an SVG" grep -q "<svg" "$dir/$name.svg"
    check "$(basename "$page") shows $rel/$name.png" grep -q "src=\"$rel/$name.png\"" "$page"
    check "$(basename "$page") links $rel/$name.svg" grep -q "href=\"$rel/$name.svg\"" "$page"
  done
}
figdir="$work/rep/figures/cobem2023"
figures "$index" "$figdir" figures/cobem2023 overview steady_zoom phase_y1 phase_z1 phase_thx1 \
  phase_y2 phase_z2 phase_thx2 spectrum order_spectrum mesh_stiffness load_duration rainflow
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
# a time series damaged inside its compressed data (found while the figures stream the rows,
# not all at load): still a refusal, exit 2, the file named, nothing published
"$gd" simulate "$src/examples/cobem2023.yaml" --set solver.duration=0.3 -o "$work/damaged" \
  --quiet > /dev/null 2>&1
python3 - "$work/damaged/timeseries.h5" <<'PY'
import os, sys
n = os.path.getsize(sys.argv[1])
with open(sys.argv[1], "r+b") as f:
    for k in range(64):  # the chunks of the middle 60 % of the file (metadata lies at its ends)
        f.seek(int(n * (0.2 + 0.6 * k / 64)))
        f.write(b"\xff" * 256)
PY
"$gd" report "$work/damaged" -o "$work/rep5" > /dev/null 2> "$work/err5"
check "damaged time series exits 2" test $? -eq 2
check "the message names timeseries.h5" grep -q "timeseries.h5" "$work/err5"
check "nothing published for a damaged run" test ! -e "$work/rep5"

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
# the sweep's curves against its first parameter (a dimensionless one here)
check "the stiffness sweep's dynamic factor is drawn" test -s "$work/res/sweep k/figures/dynamic_factor.png"
check "its x axis is mesh.stiffness_scale [-]" \
  grep -q 'alt="Dynamic factor against mesh.stiffness_scale \[-\]; lines: independent"' "$work/res/sweep k/index.html"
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

# a speed sweep with continuation both (3 speeds of 0.1 s, steady from 0.05 s): the sweep's
# page draws the dynamic factor, the DTE rms and the contact-loss fraction against gear 1's
# speed in rpm, one line per branch. The figures' text is drawn as glyph outlines (svgcairo),
# so the checks read the page, which states the axis label and the legend's names from the
# same strings the figures are drawn with, and the table of the values drawn
"$gd" sweep --set solver.duration=0.1 --set output.steady_state_from=0.05 \
  --set load.torque_step_ratio=0 --param drive.initial_speed_hz --values 20:30:3 \
  --continuation both --no-lyapunov -o "$work/speed" --quiet > /dev/null 2> "$work/sp.err"
check "speed sweep exits 0 ($(head -c 300 "$work/sp.err"))" test $? -eq 0
"$gd" report "$work/speed" > /dev/null 2> "$work/sp2.err"
check "report of the speed sweep exits 0 ($(head -c 300 "$work/sp2.err"))" test $? -eq 0
spage="$work/speed/index.html"
figures "$spage" "$work/speed/figures" figures dynamic_factor dte_rms contact_loss
for name in dynamic_factor dte_rms contact_loss; do
  check "$name: speed axis in rpm, legend up and down" \
    grep -q "alt=\"[^\"]* against gear 1 speed \[rpm\] (drive.initial_speed_hz × 60); lines: up and down\"" "$spage"
done
check "the dynamic factor's caption defines it" \
  grep -q "<b>Dynamic factor</b>: the largest mesh force .* over the static mesh force" "$spage"
# the values drawn: every row of sweep.csv, its speed x 60 in rpm, its values as the table's
curves() { # curves PAGE SWEEP.CSV FACTOR: the page's table against sweep.csv (speed x FACTOR)
  python3 - "$@" <<'PY'
import csv, html.parser, sys
page, table, factor = sys.argv[1], sys.argv[2], float(sys.argv[3])
class P(html.parser.HTMLParser):
    def __init__(self):
        super().__init__(); self.rows = []; self.on = False; self.cell = None
    def handle_starttag(self, tag, attrs):
        if tag == "table" and ("id", "sweep-curves") in attrs: self.on = True
        elif self.on and tag == "tr": self.rows.append([])
        elif self.on and tag in ("td", "th"): self.cell = ""
    def handle_endtag(self, tag):
        if tag == "table": self.on = False
        elif self.on and tag in ("td", "th"): self.rows[-1].append(self.cell); self.cell = None
    def handle_data(self, d):
        if self.cell is not None: self.cell += d
p = P(); p.feed(open(page, encoding="utf-8").read())
head, body = p.rows[0], p.rows[1:]
rows = list(csv.DictReader(open(table)))
key = [c for c in rows[0] if c.startswith("drive.initial_speed_")][0]
ok = head[1] == "gear 1 speed [rpm] (%s%s)" % (key, " × 60" if factor == 60 else "")
ok = ok and len(body) == len(rows) == 6 and {r["branch"] for r in rows} == {"up", "down"}
for b, r in zip(body, rows):
    rpm = float(r[key]) * factor
    ok = ok and b[0] == r["branch"] and abs(float(b[1]) - rpm) <= 1e-9 * rpm
    ok = ok and abs(float(b[2]) / float(r["dynamic_factor"]) - 1) < 1e-5
    ok = ok and abs(float(b[3]) / (1e6 * float(r["dte_rms[m]"])) - 1) < 1e-5
    ok = ok and float(b[4]) == float(r["contact_loss_fraction"]) and b[5] == r["status"]
if not ok: print(head, body, file=sys.stderr)
sys.exit(0 if ok else 1)
PY
}
check "the values drawn: 60 x Hz in rpm, both branches, as in sweep.csv" \
  curves "$spage" "$work/speed/sweep.csv" 60
check "sweep.csv's speeds are 20, 25 and 30 Hz (1200 .. 1800 rpm drawn)" \
  bash -c "grep -q '<tr><td>up</td><td>1200</td>' '$spage' && grep -q '<tr><td>down</td><td>1800</td>' '$spage'"
# the same tables under the key drive.initial_speed_rpm (values in rpm): drawn as they are
mkdir -p "$work/speedrpm" && cp "$work/speed/sweep.yaml" "$work/speedrpm/"
for f in sweep.csv poincare.csv; do
  python3 - "$work/speed/$f" "$work/speedrpm/$f" <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1])))
i = rows[0].index("drive.initial_speed_hz")
rows[0][i] = "drive.initial_speed_rpm"
for r in rows[1:]:
    r[i] = repr(60 * float(r[i]))
csv.writer(open(sys.argv[2], "w"), lineterminator="\n").writerows(rows)
PY
done
"$gd" report "$work/speedrpm" > /dev/null 2> "$work/sp3.err"
check "report of a drive.initial_speed_rpm sweep exits 0 ($(head -c 300 "$work/sp3.err"))" test $? -eq 0
check "drive.initial_speed_rpm: the speed axis in rpm, not x 60 again" \
  curves "$work/speedrpm/index.html" "$work/speedrpm/sweep.csv" 1
# a row that did not complete is left out of the curves, and the caption says so
mkdir -p "$work/speeddiv" && cp "$work/speed/sweep.yaml" "$work/speed/poincare.csv" "$work/speeddiv/"
awk -F, -v OFS=, 'NR == 4 { $5 = "diverged" } { print }' "$work/speed/sweep.csv" > "$work/speeddiv/sweep.csv"
"$gd" report "$work/speeddiv" > /dev/null 2> "$work/sp4.err"
check "report of a sweep with a diverged row exits 0 ($(head -c 300 "$work/sp4.err"))" test $? -eq 0
check "the diverged row is named as left out" \
  grep -q "1 row that did not complete (diverged or failed) is left out" "$work/speeddiv/index.html"

# the load law on its threshold: the captions of the load-torque figures name load.sliding,
# and under filippov the page gives run.filippov's sliding statistics and the figures shade
# the sliding intervals (T2 strictly between the relay's levels) in the sliding colour
slide_fill='fill:rgb(78.431373%,90.980392%,78.431373%)'
check "chatter run: the overview's caption names load.sliding: chatter" \
  grep -q "steady-state window shaded. load.sliding: chatter" "$index"
check "chatter run: the page names load.sliding chatter" \
  grep -q "<tr><th>load.sliding</th><td>chatter</td></tr>" "$index"
check "chatter run: no sliding band" bash -c "! grep -q '$slide_fill' '$figdir/overview.svg'"
fil="$work/runs/filippov"
"$gd" simulate "$src/examples/cobem2023.yaml" --set solver.duration=2 --set load.sliding=filippov \
  -o "$fil" --force --quiet > /dev/null 2> "$work/fil.err"
check "filippov run simulated ($(head -c 300 "$work/fil.err"))" test $? -eq 0
"$gd" report "$fil" -o "$work/filrep" > /dev/null 2> "$work/filrep.err"
check "report of the filippov run exits 0 ($(head -c 300 "$work/filrep.err"))" test $? -eq 0
filindex="$work/filrep/index.html"
figures "$filindex" "$work/filrep/figures/filippov" figures/filippov overview steady_zoom
for fig in overview steady_zoom; do
  check "filippov run: the $fig caption names load.sliding: filippov" grep -q \
    "figures/filippov/$fig.png\" alt=\"[^\"]*load.sliding: filippov: while the driven speed slides" \
    "$filindex"
  check "filippov run: $fig shades the sliding intervals" \
    grep -q "$slide_fill" "$work/filrep/figures/filippov/$fig.svg"
done
check "filippov run: the page gives the sliding statistics of summary.json" python3 -c '
import json, sys
f = json.load(open(sys.argv[1] + "/summary.json"))["run"]["filippov"]
page = open(sys.argv[2]).read()
want = ["<tr><th>load.sliding</th><td>filippov</td></tr>",
        "<td>%d entries, %d exits</td>" % (f["entries"], f["exits"]),
        "<tr><th>time sliding</th><td>%.6g s (" % f["time_s"],
        "<tr><th>equivalent torque min … max</th><td>%.4g … %.4g N·m</td>"
        % (f["torque_min"], f["torque_max"])]
missing = [w for w in want if w not in page]
assert f["entries"] > 0 and f["time_s"] > 0, f
sys.exit("missing: %s" % missing if missing else 0)' "$fil" "$filindex"

# the rows are streamed in chunks of 8192 (cli/report/report_stream.c): a 1 s run (20001
# rows, its steady state from an unaligned row) stored as HDF5 and as CSV, read by the
# HDF5 hyperslabs and the CSV lines, gives the same figures byte for byte
for fmt in hdf5 csv; do
  "$gd" simulate "$src/examples/cobem2023.yaml" --set solver.duration=1 --set output.format=$fmt \
    -o "$work/$fmt/cobem" --force --quiet 2> /dev/null
  "$gd" report "$work/$fmt/cobem" -o "$work/rep_$fmt" > /dev/null 2> "$work/rep_$fmt.err"
  check "report of the 1 s $fmt run exits 0 ($(head -c 300 "$work/rep_$fmt.err"))" test $? -eq 0
done
for name in overview steady_zoom phase_y1 phase_thx2; do
  check "$name: the same PNG from the HDF5 and the CSV rows" \
    cmp -s "$work/rep_hdf5/figures/cobem/$name.png" "$work/rep_csv/figures/cobem/$name.png"
done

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
