#!/bin/sh
# The experience-store tools end to end: plan a grasp and a pour, report the grasp as a success
# and the pour as a failure into a fresh store, export, import into another store, export again
# and compare byte for byte; the imported store warm-starts the same grasp query; a corrupt line
# is refused naming its line with nothing kept; pruning keeps the newest entries.
#   store_round_trip.sh DECANT WORKDIR
set -eu
decant=$1
dir=$2
fail() {
  echo "store_round_trip: $*" >&2
  exit 1
}
rm -rf "$dir"
mkdir -p "$dir"
scene=iiwa14_default
budget="--seed 3 --evaluations 80"

# A plan's parameters from its JSON answer ("parameters":[p1,p2,p3]).
parameters() {
  sed -n 's/.*"parameters":\[\([^]]*\)\].*/\1/p' "$1"
}

"$decant" plan grasp --scene $scene $budget --json > "$dir/grasp.json" || fail "plan grasp failed"
grasp=$(parameters "$dir/grasp.json")
[ -n "$grasp" ] || fail "no parameters in $(cat "$dir/grasp.json")"
"$decant" plan pour --scene $scene $budget --json > "$dir/pour.json" || fail "plan pour failed"
pour=$(parameters "$dir/pour.json")
[ -n "$pour" ] || fail "no parameters in $(cat "$dir/pour.json")"

"$decant" report grasp --scene $scene --parameters "$grasp" --success --score 0.5 --store "$dir/a.sqlite" \
  > "$dir/report1.out" || fail "report grasp failed"
grep -q "experience 1 stored (a success" "$dir/report1.out" || fail "report grasp: $(cat "$dir/report1.out")"
"$decant" report pour --scene $scene $budget --parameters "$pour" --stage flow_control --reason "spilled" \
  --store "$dir/a.sqlite" > "$dir/report2.out" || fail "report pour failed"
grep -q "experience 2 stored (a bad example" "$dir/report2.out" || fail "report pour: $(cat "$dir/report2.out")"

"$decant" store export --store "$dir/a.sqlite" --out "$dir/a.jsonl" || fail "export a failed"
[ "$(wc -l < "$dir/a.jsonl")" -eq 2 ] || fail "a.jsonl has $(wc -l < "$dir/a.jsonl") lines, expected 2"
"$decant" store import --store "$dir/b.sqlite" --in "$dir/a.jsonl" > "$dir/import.out" || fail "import failed"
grep -q "imported 2 entries" "$dir/import.out" || fail "import: $(cat "$dir/import.out")"
"$decant" store export --store "$dir/b.sqlite" > "$dir/b.jsonl" || fail "export b failed"
cmp "$dir/a.jsonl" "$dir/b.jsonl" || fail "the re-exported entries differ from the exported ones"

# The imported success warm-starts the grasp query it came from.
"$decant" plan grasp --scene $scene $budget --store "$dir/b.sqlite" > "$dir/warm.out" || fail "warm plan failed"
grep -q "start source: database (1 of 1 stored candidates valid" "$dir/warm.out" || fail "no warm start: $(cat "$dir/warm.out")"

# A corrupt line: refused naming the line, nothing of the batch kept.
cp "$dir/a.jsonl" "$dir/bad.jsonl"
echo '{"planner": "grasp", "parameters": [1, 2' >> "$dir/bad.jsonl"
if "$decant" store import --store "$dir/b.sqlite" --in "$dir/bad.jsonl" 2> "$dir/bad.err"; then
  fail "a corrupt import succeeded"
fi
grep -q "line 3" "$dir/bad.err" || fail "the import error does not name line 3: $(cat "$dir/bad.err")"
"$decant" store stats --store "$dir/b.sqlite" | grep -q ": 2 entries" || fail "the failed import changed the store"

# Pruning to the newest entry.
"$decant" store import --store "$dir/c.sqlite" --in "$dir/a.jsonl" > /dev/null || fail "import c failed"
"$decant" store prune --store "$dir/c.sqlite" --keep 1 > "$dir/prune.out" || fail "prune failed"
grep -q "pruned 1 entries of .* (1 left)" "$dir/prune.out" || fail "prune: $(cat "$dir/prune.out")"
"$decant" store export --store "$dir/c.sqlite" | grep -q '"planner":"pour"' || fail "prune did not keep the newest entry"
# A rim grasp's outcome is filed under its family (grasp_rim), apart from the body's grasps.
"$decant" report grasp --scene $scene --parameters 0.1,-0.2,0.5 --success --family rim --store "$dir/d.sqlite" \
  > /dev/null || fail "report grasp --family rim failed"
"$decant" store stats --store "$dir/d.sqlite" > "$dir/stats_d.out" || fail "stats d failed"
grep -q "grasp_rim: 1 entries" "$dir/stats_d.out" || fail "the rim outcome is not grasp_rim's: $(cat "$dir/stats_d.out")"
grep -q "  grasp: 0 entries" "$dir/stats_d.out" || fail "the rim outcome reached the body's grasps: $(cat "$dir/stats_d.out")"
echo "store_round_trip: ok"
