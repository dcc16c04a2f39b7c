#!/usr/bin/env bash
# The five scenarios beyond the paper's (docs/scenarios.md): each validates, renders, runs with
# CVTR, with the shipped model (when the neural plugin is built) and with the rule-based ego, and
# has zero traffic-vs-traffic collisions over 1000 flow sets without an ego.
set -u
bin="$1"
neural="$2"  # ON when the neural plugin is built
flows="${3:-1000}"  # flow sets checked for traffic-vs-traffic collisions (the sanitizer build: fewer)
root="$(cd "$(dirname "$0")/../.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
check() {  # name, command...
  local name="$1"
  shift
  if "$@" >"$tmp/out" 2>&1; then echo "ok   $name"; else echo "FAIL $name"; tail -5 "$tmp/out"; fails=$((fails + 1)); fi
}
for s in roundabout left_turn_across on_ramp lane_drop curved_highway; do
  f="$root/scenarios/$s.yaml"
  check "$s: validates" "$bin" validate "$f"
  check "$s: renders" "$bin" render "$f" -o "$tmp/$s.png"
  check "$s: runs with CVTR" "$bin" run "$f" --predictor cvtr --episodes 2
  check "$s: runs with the rule-based ego" "$bin" run "$f" --driver rule --episodes 2
  if [ "$neural" = ON ]; then check "$s: runs with the shipped model" "$bin" run "$f" --episodes 1; fi
  "$bin" calibrate "$f" --flows "$flows" >"$tmp/cal" 2>/dev/null
  if grep -q "flow sets x .*traffic-vs-traffic collisions 0$" "$tmp/cal"; then
    echo "ok   $s: no traffic-vs-traffic collision in $flows flow sets"
  else
    echo "FAIL $s: traffic-vs-traffic collisions in $flows flow sets"; head -1 "$tmp/cal"; fails=$((fails + 1))
  fi
done
[ "$neural" = ON ] || echo "note: the neural plugin is not built: the shipped model's runs were not tried"
[ "$fails" -eq 0 ] && echo "PASS" || { echo "$fails failed"; exit 1; }
