#!/bin/sh
# `decant plan grasp --server` against a real `decant serve` on a free loopback port with a bearer
# token: refused without the token (UNAUTHENTICATED, exit 1), answered with it, and the same seed
# gives the same plan over the server as in process; then the server stops cleanly on SIGTERM.
#   plan_over_server.sh DECANT CONFIG WORKDIR
set -eu
decant=$1
config=$2
dir=$3
fail() {
  echo "plan_over_server: $*" >&2
  [ -f "$dir/serve.out" ] && sed 's/^/  serve: /' "$dir/serve.out" >&2
  exit 1
}
rm -rf "$dir"
mkdir -p "$dir"

"$decant" serve --config "$config" > "$dir/serve.out" 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT

# The address from the "listening on HOST:PORT" line (at most 20 s).
address=
tries=0
while [ -z "$address" ]; do
  kill -0 $server 2>/dev/null || fail "the server exited before listening"
  [ $tries -lt 200 ] || fail "no 'listening on' line within 20 s"
  sleep 0.1
  tries=$((tries + 1))
  address=$(sed -n 's/.*listening on \([^ ]*\) .*/\1/p' "$dir/serve.out")
done
echo "server at $address"

query="plan grasp --scene iiwa14_default --seed 4 --evaluations 80"
if "$decant" $query --server "$address" > "$dir/none.out" 2>&1; then
  fail "a call without the token succeeded"
else
  code=$?
  [ $code -eq 1 ] || fail "without the token: exit $code, expected 1"
fi
grep -q "UNAUTHENTICATED" "$dir/none.out" || fail "without the token: $(cat "$dir/none.out")"

"$decant" $query --server "$address" --token cli-test-token --deadline 20 --json > "$dir/json.out" ||
  fail "plan over the server failed: $(cat "$dir/json.out")"
grep -q '"status":"SUCCESS"' "$dir/json.out" || fail "not a success: $(cat "$dir/json.out")"
grep -q '"grasp_pose":{"position"' "$dir/json.out" || fail "no grasp_pose: $(cat "$dir/json.out")"

"$decant" $query --server "$address" --token cli-test-token > "$dir/remote.out" || fail "readable plan failed"
"$decant" $query > "$dir/local.out" || fail "in-process plan failed"
remote=$(grep "parameters:" "$dir/remote.out")
local_=$(grep "parameters:" "$dir/local.out")
[ -n "$remote" ] && [ "$remote" = "$local_" ] || fail "server and in-process plans differ: '$remote' vs '$local_'"
grep -q "(server $address)" "$dir/remote.out" || fail "the summary does not name the server: $(cat "$dir/remote.out")"

kill -TERM $server
code=0
wait $server || code=$?
trap - EXIT
[ $code -eq 0 ] || fail "the server exited with $code after SIGTERM"
grep -q "decant serve: stopped" "$dir/serve.out" || fail "no clean stop"
echo "plan_over_server: ok ($remote)"
