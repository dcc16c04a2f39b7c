#!/usr/bin/env bash
# Faults: real runs killed with SIGKILL at pseudo-random moments (some inside checkpoint writes:
# a checkpoint every episode), resumed each time from the last complete checkpoint, must end with
# exactly the files of an uninterrupted run. A killed bench leaves no partial result and reruns to
# the same one.
# Usage: kill_resume.sh BINARY
set -u
bin="$1"
root="$(cd "$(dirname "$0")/../.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
RANDOM=20261216  # the kill moments are the same on every run of the test

# Sleeps a pseudo-random time in [lo, hi) milliseconds.
nap() { local lo=$1 hi=$2; sleep "$(awk -v r=$RANDOM -v lo="$lo" -v hi="$hi" 'BEGIN { printf "%.3f", (lo + r % (hi - lo)) / 1000 }')"; }

compare() {  # name, reference folder, resumed folder, files...
  local name="$1" ref="$2" got="$3"
  shift 3
  for f in "$@"; do
    if ! cmp -s "$ref/$f" "$got/$f"; then
      echo "FAIL $name: $f differs from the uninterrupted run"
      fails=$((fails + 1))
      return
    fi
  done
  echo "ok   $name: $* identical to the uninterrupted run"
}

# Runs "$@" (a fresh start) or the resume command until it exits 0, killing it `kills` times.
killed_run() {  # dir, kills, lo_ms, hi_ms, resume-command (one string), start command...
  local dir="$1" kills="$2" lo="$3" hi="$4" resume="$5"
  shift 5
  local k=0 rc=1 mid=0
  while [ "$rc" -ne 0 ]; do
    if [ -e "$dir/checkpoint/state.json" ] || [ -e "$dir/checkpoint.old/state.json" ]; then
      $resume >"$tmp/log" 2>&1 &
    else
      "$@" >"$tmp/log" 2>&1 &
    fi
    local pid=$!
    if [ "$k" -lt "$kills" ]; then
      if [ $((k % 2)) -eq 1 ]; then
        # Every other kill lands inside a checkpoint write: as soon as checkpoint.new/ appears.
        local waited=0
        while [ ! -d "$dir/checkpoint.new" ] && [ "$waited" -lt 200000 ] && kill -0 "$pid" 2>/dev/null; do waited=$((waited + 1)); done
        nap 0 5
      else
        nap "$lo" "$hi"
      fi
      [ -d "$dir/checkpoint.new" ] && mid=$((mid + 1))
      kill -9 "$pid" 2>/dev/null
      k=$((k + 1))
    fi
    wait "$pid" 2>/dev/null
    rc=$?
    if [ "$k" -ge "$kills" ] && [ "$rc" -ne 0 ] && [ "$rc" -ne 137 ]; then
      echo "FAIL $dir: exit $rc after the kills"; cat "$tmp/log"; fails=$((fails + 1)); return
    fi
  done
  echo "     $(basename "$dir"): $kills kills ($mid while a checkpoint was being written)"
}

# --- interplay train (the paper's online learning), a checkpoint every episode
cat >"$tmp/train.yaml" <<EOF
scenarios: ["$root/scenarios/merge.yaml", "$root/scenarios/overtake.yaml"]
episodes: 10
min_buffer_episodes: 1
steps_per_episode: 2
batch: 4
checkpoint_every: 1
threads: 1
seed: 5
EOF
"$bin" train --config "$tmp/train.yaml" -o "$tmp/train_full" >/dev/null 2>&1 || { echo "FAIL train: the uninterrupted run"; exit 1; }
killed_run "$tmp/train_part" 8 300 2500 "$bin train --resume $tmp/train_part" "$bin" train --config "$tmp/train.yaml" -o "$tmp/train_part"
compare "train killed 8 times" "$tmp/train_full" "$tmp/train_part" model.ipred predictor_log.csv planner_log.csv buffer.bin

# --- SIGINT (Ctrl-C) and SIGTERM (Slurm's scancel, time limit): train saves and exits 128 + the
# signal, so a scheduler or `interplay experiment` cannot take a stopped run for a finished one.
signalled_run() {  # dir, signal, expected exit, command...
  local dir="$1" sig="$2" want="$3"
  shift 3
  # Once it has logged an episode of its own (its handlers are installed by then).
  local target=$(($(cat "$dir/planner_log.csv" 2>/dev/null | wc -l) + 1))
  [ "$target" -lt 3 ] && target=3
  "$@" >"$tmp/log" 2>&1 &
  local pid=$! waited=0
  while [ "$(cat "$dir/planner_log.csv" 2>/dev/null | wc -l)" -lt "$target" ] && [ "$waited" -lt 600 ] && kill -0 "$pid" 2>/dev/null; do
    sleep 0.05
    waited=$((waited + 1))
  done
  kill -s "$sig" "$pid" 2>/dev/null
  wait "$pid"
  local rc=$?
  if [ "$rc" -eq "$want" ] && grep -q "interrupted, checkpoint saved" "$tmp/log"; then
    echo "ok   $(basename "$dir"): SIG$sig saves and exits $rc"
  else
    echo "FAIL $(basename "$dir"): SIG$sig gave exit $rc (expected $want and a saved checkpoint)"; cat "$tmp/log"; fails=$((fails + 1))
  fi
}
signalled_run "$tmp/train_sig" INT 130 "$bin" train --config "$tmp/train.yaml" -o "$tmp/train_sig"
signalled_run "$tmp/train_sig" TERM 143 "$bin" train --resume "$tmp/train_sig"
"$bin" train --resume "$tmp/train_sig" >/dev/null 2>&1 || { echo "FAIL train: resuming after the signals"; fails=$((fails + 1)); }
compare "train stopped by SIGINT and SIGTERM" "$tmp/train_full" "$tmp/train_sig" model.ipred predictor_log.csv planner_log.csv buffer.bin

# --- interplay train-rl (SAC, the flat extractor to keep it short), a checkpoint every episode
rl=(--algo sac --budget 700 --set checkpoint_every=1 --set sac.extractor.kind=flat --set sac.learning_starts=50 --set seed=2)
"$bin" train-rl "${rl[@]}" -o "$tmp/rl_full" >/dev/null 2>&1 || { echo "FAIL train-rl: the uninterrupted run"; exit 1; }
killed_run "$tmp/rl_part" 6 300 2000 "$bin train-rl --resume $tmp/rl_part" "$bin" train-rl "${rl[@]}" -o "$tmp/rl_part"
# (planner_log.csv's last column is each episode's wall time.)
for d in rl_full rl_part; do cut -d, -f1-10 "$tmp/$d/planner_log.csv" >"$tmp/$d/planner_log.nowall"; done
compare "train-rl killed 6 times" "$tmp/rl_full" "$tmp/rl_part" policy.pt planner_log.nowall rl_log.csv

signalled_run "$tmp/rl_sig" TERM 143 "$bin" train-rl "${rl[@]}" -o "$tmp/rl_sig"
"$bin" train-rl --resume "$tmp/rl_sig" >/dev/null 2>&1 || { echo "FAIL train-rl: resuming after SIGTERM"; fails=$((fails + 1)); }
cut -d, -f1-10 "$tmp/rl_sig/planner_log.csv" >"$tmp/rl_sig/planner_log.nowall"
compare "train-rl stopped by SIGTERM" "$tmp/rl_full" "$tmp/rl_sig" policy.pt planner_log.nowall rl_log.csv

# --- interplay bench: a kill leaves no partial result; the rerun gives the uninterrupted one
"$bin" bench --predictor cvtr --seeds 0-199 -o "$tmp/bench_full" >/dev/null 2>&1
for k in 1 2 3; do
  "$bin" bench --predictor cvtr --seeds 0-199 -o "$tmp/bench_part" >/dev/null 2>&1 &
  pid=$!
  nap 50 600
  kill -9 "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null
  for f in "$tmp"/bench_part/*; do
    [ -e "$f" ] || continue
    case "$f" in
      *.tmp*) ;;  # a temporary being written: never read by anyone
      *.json) python3 -c 'import json, sys; json.load(open(sys.argv[1]))' "$f" 2>/dev/null \
                || { echo "FAIL bench: $f is not a complete JSON document after a kill"; fails=$((fails + 1)); } ;;
    esac
  done
done
"$bin" bench --predictor cvtr --seeds 0-199 -o "$tmp/bench_part" >/dev/null 2>&1
compare "bench killed 3 times, then rerun" "$tmp/bench_full" "$tmp/bench_part" episodes.csv bench.md

if [ "$fails" -ne 0 ]; then
  echo "$fails failed"
  exit 1
fi
echo "all kill/resume cases passed"
