#!/usr/bin/env bash
# Two-axle outputs byte for byte between two ihsim binaries (issue 22: generalising the engine to N
# axles must leave every two-axle result unchanged).
# usage: tools/compare_two_axle.sh BASE_BIN NEW_BIN [OUTDIR]
# Runs every shipped scenario (scenarios/*.ini) with every shipped suspension (models/suspensions,
# realistic/ included) through `ihsim batch` with each binary, then compares every trace.csv and
# summary.json (its wall-clock "timing" block, the last, cut off),
# and the fixed-body analyses (analyze --json, props bounce/roll/pitch/warp, linearize) per
# suspension. Prints one line per difference and a count; exit 0 when all are identical, 1 otherwise.
set -u
base=${1:?usage: compare_two_axle.sh BASE_BIN NEW_BIN [OUTDIR]}
new=${2:?usage: compare_two_axle.sh BASE_BIN NEW_BIN [OUTDIR]}
out=${3:-$(mktemp -d /tmp/ihsim_cmp.XXXXXX)}
susp=$(ls models/suspensions/*.ini models/suspensions/realistic/*.ini | paste -sd, -)
for tag in base new; do
  bin=$base; [ "$tag" = new ] && bin=$new
  rm -rf "$out/$tag"; mkdir -p "$out/$tag"
  "$bin" batch --scenarios 'scenarios/*.ini' --suspensions "$susp" -j 2 -o "$out/$tag/batch" \
    >/dev/null 2>"$out/$tag/batch.err"
  echo "batch exit $?" >"$out/$tag/status"
  for s in models/suspensions/*.ini models/suspensions/realistic/*.ini; do
    n=$(echo "$s" | tr / _)
    "$bin" analyze "$s" --json -o "$out/$tag/analyze_$n.json" >/dev/null 2>&1
    echo "analyze $n exit $?" >>"$out/$tag/status"
    for m in bounce roll pitch warp; do
      "$bin" props "$s" --mode $m -o "$out/$tag/props_${m}_$n.csv" >/dev/null 2>&1
      echo "props $m $n exit $?" >>"$out/$tag/status"
    done
  done
  for sc in bump random_road sis; do
    "$bin" analyze scenarios/$sc.ini --json -o "$out/$tag/analyze_scen_$sc.json" >/dev/null 2>&1
    echo "analyze scenario $sc exit $?" >>"$out/$tag/status"
    "$bin" linearize scenarios/$sc.ini -o "$out/$tag/lin_$sc.json" >/dev/null 2>&1
    echo "linearize $sc exit $?" >>"$out/$tag/status"
  done
  find "$out/$tag/batch" -name summary.json | while read -r f; do
    awk '/^  "timing": \{/ { exit } { print }' "$f" >"$f.cmp"
  done
done
ndiff=0; nfile=0
cmpone() { nfile=$((nfile + 1)); cmp -s "$1" "$2" || { echo "differs: ${1#$out/base/}"; ndiff=$((ndiff + 1)); }; }
cmpone "$out/base/status" "$out/new/status"
while read -r f; do
  cmpone "$f" "$out/new/${f#$out/base/}"
done < <(find "$out/base" \( -name trace.csv -o -name 'summary.json.cmp' -o -name 'analyze_*' -o -name 'props_*' \
          -o -name 'lin_*' -o -name summary.csv \) | sort)
nb=$(find "$out/base" -name trace.csv | wc -l); nn=$(find "$out/new" -name trace.csv | wc -l)
[ "$nb" = "$nn" ] || { echo "trace count differs: $nb against $nn"; ndiff=$((ndiff + 1)); }
echo "compare_two_axle: $nfile files compared ($nb runs), $ndiff differ (in $out)"
[ "$ndiff" = 0 ]
