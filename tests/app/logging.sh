#!/usr/bin/env bash
# Diagnostics through one logger (app/src/core/log.cpp): the levels filter stderr as documented, every
# kind of run folder gets interplay.log (header, debug lines), a resume appends to it, --json stdout
# stays one valid JSON document at any level, and the libraries print nothing.
set -u
bin="$1"
root="$(cd "$(dirname "$0")/../.." && pwd)"
cd "$root"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
ok() { echo "ok   $1"; }
fail() { echo "FAIL $1"; fails=$((fails + 1)); }

train_tiny() {  # folder, extra flags...
  local dir="$1"
  shift
  "$bin" "$@" train scenarios/merge.yaml --episodes 3 --min-buffer 1 --steps-per-episode 1 --batch 2 --threads 1 -o "$dir"
}

# Levels: a 3-episode training prints its last episode at info, every episode at debug, nothing
# with --quiet or --log-level error.
train_tiny "$tmp/t_info" >/dev/null 2>"$tmp/info.err"
train_tiny "$tmp/t_debug" -v >/dev/null 2>"$tmp/debug.err"
train_tiny "$tmp/t_quiet" --quiet >/dev/null 2>"$tmp/quiet.err"
train_tiny "$tmp/t_error" --log-level error >/dev/null 2>"$tmp/error.err"
n_info=$(grep -c '^\[train\] episode' "$tmp/info.err")
n_debug=$(grep -c '^\[train\] episode' "$tmp/debug.err")
[ "$n_info" -eq 1 ] && ok "info: one progress line (the last episode)" || { fail "info: $n_info progress lines, want 1"; cat "$tmp/info.err"; }
[ "$n_debug" -eq 3 ] && ok "-v: every episode" || { fail "-v: $n_debug progress lines, want 3"; cat "$tmp/debug.err"; }
[ ! -s "$tmp/quiet.err" ] && ok "--quiet: nothing on stderr" || { fail "--quiet printed"; cat "$tmp/quiet.err"; }
[ ! -s "$tmp/error.err" ] && ok "--log-level error: nothing on stderr" || { fail "--log-level error printed"; cat "$tmp/error.err"; }
"$bin" --log-level loud validate scenarios/merge.yaml >/dev/null 2>"$tmp/bad.err"
[ $? -eq 2 ] && grep -q "expected trace, debug, info, warn, error or off" "$tmp/bad.err" && ok "a bad --log-level is an error" \
  || { fail "--log-level loud"; cat "$tmp/bad.err"; }

# The folder's log: whatever the stderr level, every episode at debug, with the header.
for d in t_info t_quiet; do
  log="$tmp/$d/interplay.log"
  if [ -f "$log" ] && grep -q '\[debug\] ---- .*interplay.* train' "$log" && grep -q '\[debug\] code: interplay' "$log" &&
     grep -q '\[debug\] machine: .*kernel set' "$log" && [ "$(grep -c '\[train\] episode' "$log")" -eq 3 ]; then
    ok "$d/interplay.log: header and every episode"
  else
    fail "$d/interplay.log"; cat "$log"
  fi
done

# A resume appends: two sittings' headers and a line saying it resumed.
"$bin" train --resume "$tmp/t_info" --episodes 4 >/dev/null 2>&1
log="$tmp/t_info/interplay.log"
if [ "$(grep -c -- '---- ' "$log")" -eq 2 ] && grep -q "\[debug\] resumed from $tmp/t_info's last checkpoint" "$log" &&
   [ "$(grep -c '\[train\] episode' "$log")" -eq 4 ]; then
  ok "a resumed training appends to its log"
else
  fail "resume log"; cat "$log"
fi

# An error after the folder's log is open lands there too, with the command that met it.
printf 'not json' >"$tmp/t_quiet/checkpoint/state.json"
"$bin" train --resume "$tmp/t_quiet" >/dev/null 2>"$tmp/resume.err"
if [ "$(wc -l <"$tmp/resume.err")" -eq 1 ] && grep -q '\[error\] interplay: error: .*state.json' "$tmp/t_quiet/interplay.log"; then
  ok "an error: one line on stderr, and in the folder's log"
else
  fail "error in the log"; cat "$tmp/resume.err" "$tmp/t_quiet/interplay.log"
fi

# Every kind of run folder gets one.
"$bin" run scenarios/merge.yaml --predictor cvtr --episodes 2 -o "$tmp/run" >/dev/null 2>&1
"$bin" bench scenarios/overtake.yaml --predictor cvtr --seeds 0-1 -o "$tmp/bench" >/dev/null 2>&1
"$bin" evaluate scenarios/overtake.yaml --drive cvtr --predictor cvtr --seeds 0 -o "$tmp/evaluate" >/dev/null 2>&1
"$bin" train-rl --algo ppo --budget 200 --seed 1 --set threads=1 -o "$tmp/train-rl" >/dev/null 2>&1
printf 'scenarios: [scenarios/overtake.yaml]\ntest_seeds: "0-1"\ntraining_seeds: [1]\ncvtr: true\nours: {enabled: false}\nno_interaction: {enabled: false}\nno_exploration: {enabled: false}\nppo: {enabled: false}\nsac: {enabled: false}\ntd3: {enabled: false}\n' >"$tmp/exp.yaml"
"$bin" experiment "$tmp/exp.yaml" -o "$tmp/experiment" >/dev/null 2>&1
for d in run bench evaluate train-rl experiment experiment/bench/cvtr-fixed/shard0; do
  [ -s "$tmp/$d/interplay.log" ] && grep -q -- '---- ' "$tmp/$d/interplay.log" && ok "$d/interplay.log" || { fail "no $d/interplay.log"; ls -la "$tmp/$d"; }
done
grep -q 'todo bench/cvtr-fixed/shard0: interplay bench' "$tmp/experiment/interplay.log" && ok "the experiment's log names its jobs" \
  || { fail "experiment log"; cat "$tmp/experiment/interplay.log"; }
if command -v sumo >/dev/null && command -v netconvert >/dev/null; then
  "$bin" calibrate scenarios/overtake.yaml --flows 1 --sumo -o "$tmp/calibrate" >/dev/null 2>&1
  [ -s "$tmp/calibrate/interplay.log" ] && ok "calibrate/interplay.log" || fail "no calibrate/interplay.log"
else
  echo "skip calibrate/interplay.log: sumo is not installed"
fi

# --json: stdout is one JSON document whatever the level.
for level in -v --quiet "--log-level trace"; do
  # shellcheck disable=SC2086
  "$bin" $level --json run scenarios/merge.yaml --predictor cvtr --episodes 2 -o "$tmp/j" 2>/dev/null >"$tmp/j.json"
  python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$tmp/j.json" && ok "--json with $level: valid JSON" || fail "--json with $level"
done

# The libraries print nothing: they report through callbacks and return values.
if grep -rnE 'std::(cout|cerr|clog)|[^sn]printf\(|\bputs\(|fprintf\(' sim planner predictor learn --include='*.cpp' --include='*.hpp' >"$tmp/prints"; then
  fail "a library prints:"; cat "$tmp/prints"
else
  ok "no library prints"
fi

if [ "$fails" -ne 0 ]; then
  echo "$fails failed"
  exit 1
fi
echo "all logging checks passed"
