#!/usr/bin/env bash
# The binary on broken input: one clear line on stderr, a non-zero exit (2 for configuration
# errors), never a crash.
set -u
bin="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0

expect_error() {  # name, expected exit code, expected text, command...
  local name="$1" code="$2" text="$3"
  shift 3
  "$@" >"$tmp/out" 2>"$tmp/err"
  local rc=$?
  local lines
  lines=$(wc -l <"$tmp/err")
  if [ "$rc" -ne "$code" ] || [ "$lines" -ne 1 ] || ! grep -qF -- "$text" "$tmp/err"; then
    echo "FAIL $name: exit $rc (want $code), $lines stderr lines (want 1), want text: $text"
    cat "$tmp/err"
    fails=$((fails + 1))
  else
    echo "ok   $name: $(cat "$tmp/err")"
  fi
}

printf 'name: x\nnetwork:\n  roads:\n    - id: a\n      start: {x: 0, y: 0}\n      heading_deg: 0\n      lanes: -1\n      segments: [{straight: 10}]\nego: {start: {x: 1, y: 0}, goal: {x: 9, y: 0}}\n' >"$tmp/neg.yaml"
expect_error "negative lane count" 2 "neg.yaml:7: network.roads[0].lanes: expected an integer in [1, 16], got -1" \
  "$bin" validate "$tmp/neg.yaml"
printf 'name: [unclosed\n' >"$tmp/syntax.yaml"
expect_error "syntax error" 2 "syntax.yaml:" "$bin" validate "$tmp/syntax.yaml"
printf '\x00\x01\xff\xfe garbage' >"$tmp/binary.yaml"
expect_error "binary garbage" 2 "binary.yaml" "$bin" validate "$tmp/binary.yaml"
expect_error "missing file" 2 "cannot open" "$bin" validate "$tmp/none.yaml"
mkdir -p "$tmp/folder"
expect_error "a folder as the scenario" 2 "folder: is a folder: expected a file (the scenario file)" "$bin" validate "$tmp/folder"
expect_error "a folder as --config" 2 "folder: is a folder: expected a file (the configuration file)" "$bin" train --config "$tmp/folder" -o "$tmp/t0"
expect_error "a folder as the leader CSV" 1 "folder: is a folder: expected a file" "$bin" follow "$tmp/folder"
expect_error "a folder as a bench result" 1 "folder: is a folder: expected a file" "$bin" bench-merge "$tmp/folder" -o "$tmp/m0"
scenario="$(dirname "$0")/../../scenarios/overtake.yaml"
expect_error "render to unknown format" 1 "x.gif: unknown picture format" "$bin" render "$scenario" -o "$tmp/x.gif"
# A missing folder is made (as -o folders are); one that cannot be made is an error naming it.
"$bin" render "$scenario" -o "$tmp/new/dir/x.png" >/dev/null 2>&1 && [ -s "$tmp/new/dir/x.png" ] \
  && echo "ok   render into a new folder" || { echo "FAIL render into a new folder"; fails=$((fails + 1)); }
touch "$tmp/plainfile"
expect_error "render below a plain file" 1 "$tmp/plainfile/dir: cannot create the folder" "$bin" render "$scenario" -o "$tmp/plainfile/dir/x.png"
expect_error "unknown flag" 2 "--bogus" "$bin" validate "$scenario" --bogus
expect_error "bad flag value" 2 "--episodes" "$bin" run "$scenario" --episodes -3
# The kernel sets: a bad INTERPLAY_KERNELS is an error for every command, naming the accepted values.
expect_error "unknown INTERPLAY_KERNELS" 2 "INTERPLAY_KERNELS=avx9: unknown kernel set (expected auto, avx512, avx2 or scalar)" \
  env INTERPLAY_KERNELS=avx9 "$bin" validate "$scenario"
expect_error "unknown perf --kernels" 2 "--kernels: avx9 not in {active,all,avx512,avx2,scalar}" "$bin" perf predictor --kernels avx9

printf 'planner:\n  cost:\n    weights: {speed: -1}\n' >"$tmp/bad_config.yaml"
expect_error "run: bad --config" 2 "bad_config.yaml:3: planner.cost.weights.speed: expected a number in [0, 1000], got -1" \
  "$bin" run "$scenario" --predictor cvtr --config "$tmp/bad_config.yaml"
expect_error "run: unknown --set key" 2 "--set: planner.cost.weight.speed: unknown key; did you mean" \
  "$bin" run "$scenario" --predictor cvtr --set planner.cost.weight.speed=1
expect_error "run: alias checked by the schema" 2 "--scheme: world.scheme: expected one of ballistic, euler" \
  "$bin" run "$scenario" --predictor cvtr --scheme bogus
expect_error "train: bad --set" 2 "--set: optim.learning_rate: expected a number" \
  "$bin" train --set optim.learning_rate=fast -o "$tmp/t"
expect_error "train: flags that do not apply to --resume" 1 "--batch: not with --resume" \
  "$bin" train --resume "$tmp/t" --batch 4
# The RL baselines: unknown algorithm, configuration errors, corrupt policy and checkpoint files.
expect_error "train-rl: unknown algorithm" 2 "--algo: algo: expected one of ppo, sac, td3, got \"dqn\"" \
  "$bin" train-rl --algo dqn -o "$tmp/rl"
printf 'ppo:\n  n_steps: 0\n' >"$tmp/rl_bad.yaml"
expect_error "train-rl: bad --config" 2 "rl_bad.yaml:2: ppo.n_steps: expected an integer in [1, 1e+07], got 0" \
  "$bin" train-rl --config "$tmp/rl_bad.yaml" -o "$tmp/rl"
expect_error "train-rl: flags that do not apply to --resume" 1 "--algo: not with --resume" "$bin" train-rl --resume "$tmp/rl" --algo sac
printf 'episodes,timesteps\n1,oops\n' >"$tmp/bad_log.csv"
expect_error "train-rl: bad --budget-from" 1 "bad_log.csv:2: timesteps: expected a count" "$bin" train-rl --budget-from "$tmp/bad_log.csv" -o "$tmp/rl"
# Cases that need the LibTorch side (absent from the sanitizer build, which runs this script too).
if [ -e "$(dirname "$bin")/../lib/interplay/libinterplay_neural.so" ]; then
  expect_error "train-rl: heads that do not divide d_model" 1 "d_model 100 does not divide into 8 heads" \
    "$bin" train-rl --set ppo.extractor.d_model=100 --budget 10 -o "$tmp/rl"
  expect_error "train-rl: resume without a checkpoint" 1 "no checkpoint to resume from" "$bin" train-rl --resume "$tmp/none"
  printf 'PK\x03\x04 not really a zip' >"$tmp/policy.pt"
  expect_error "bench: corrupt policy" 1 "policy.pt: not a readable agent archive" "$bin" bench --policy "$tmp/policy.pt" --seeds 0
  expect_error "bench: missing policy" 1 "none.pt: cannot open the policy (no such file)" "$bin" bench --policy "$tmp/none.pt" --seeds 0
  expect_error "evaluate --drive a missing model" 1 "$tmp/none.ipred: cannot open" "$bin" evaluate --drive "$tmp/none.ipred" --seeds 0
else
  echo "skip the train-rl and bench --policy cases that need libinterplay_neural.so (not built here)"
fi
# Several problems in one file: all of them, one line each.
printf 'replan_every: 0
world: {scheme: x}
' >"$tmp/two_errors.yaml"
"$bin" bench --predictor cvtr --seeds 0 --config "$tmp/two_errors.yaml" >"$tmp/out" 2>"$tmp/err"
if [ $? -eq 2 ] && [ "$(wc -l <"$tmp/err")" -eq 2 ] && grep -q "two_errors.yaml:1: replan_every" "$tmp/err" && grep -q "two_errors.yaml:2: world.scheme" "$tmp/err"; then
  echo "ok   every error of a file at once"
else
  echo "FAIL every error of a file at once"; cat "$tmp/err"; fails=$((fails + 1))
fi

printf 't,position,speed\n0,30,10\n0.1,31,10\n0.2,32,10\n' >"$tmp/leader.csv"
printf 't,position,speed\n0,30,10\n0.1,oops,10\n' >"$tmp/bad_leader.csv"
expect_error "follow: bad CSV" 1 "bad_leader.csv:3: position: expected a number" "$bin" follow "$tmp/bad_leader.csv"
expect_error "follow: bad --idm" 1 "unknown key \"vmax\"" "$bin" follow "$tmp/leader.csv" --idm vmax=3
printf 't,position,speed\n0,30,10\n0.1,nan,10\n' >"$tmp/nan_leader.csv"
expect_error "follow: NaN in the CSV" 1 "nan_leader.csv:3: position: expected a number, got \"nan\"" "$bin" follow "$tmp/nan_leader.csv"
printf 't,position,speed\n0,30,10\n0.1,31,10\n0.2,90,10\n' >"$tmp/jump_leader.csv"
expect_error "follow: positions that contradict the speeds" 1 "jump_leader.csv:4: position: moves 59 m in 0.1 s while the speeds say 10 m/s" \
  "$bin" follow "$tmp/jump_leader.csv"
expect_error "follow: a follower starting inside its leader" 1 "--follower-start: the follower's front bumper is 2 m inside its leader" \
  "$bin" follow "$tmp/leader.csv" --follower-start 27,10
# Exact integers: no sign, exponent or wrap-around; shards i/n and nothing else.
expect_error "run: negative --seed" 2 'expected a seed: an integer in [0, 9000000000000000], got "-1"' \
  "$bin" run "$scenario" --predictor cvtr --seed -1
expect_error "run: overflowing --seed" 2 'got "99999999999999999999"' "$bin" run "$scenario" --predictor cvtr --seed 99999999999999999999
expect_error "export-sumo: --seed 1e3" 2 'got "1e3"' "$bin" export-sumo "$scenario" --seed 1e3 -o "$tmp/x"
expect_error "bench: --seeds above the limit" 1 "above the largest seed, 9000000000000000" "$bin" bench --predictor cvtr --seeds 99999999999999999999
expect_error "bench: a --seeds range spanning 9e15 seeds" 1 "lists more than 10000000 seeds (the limit of one benchmark" \
  "$bin" bench --predictor cvtr --seeds 0-9000000000000000
expect_error "bench: a --seeds range backwards" 1 'bad range "5-3": expected LO-HI with LO <= HI' "$bin" bench --predictor cvtr --seeds 5-3
expect_error "bench: --shard 1/2x" 1 'expected i/n with 0 <= i < n <= 100000, got "1/2x"' "$bin" bench --predictor cvtr --shard 1/2x
expect_error "bench: --shard 0/1/5" 1 'got "0/1/5"' "$bin" bench --predictor cvtr --shard 0/1/5
expect_error "bench: --shard 2/2" 1 'got "2/2"' "$bin" bench --predictor cvtr --shard 2/2
expect_error "run: a traffic value" 2 "--set: traffic.driver.idm.krauss_release: this command takes no traffic values (bench and calibrate do" \
  "$bin" run "$scenario" --set traffic.driver.idm.krauss_release=true
expect_error "bench: a traffic value neither driver nor vehicle" 1 "--set traffic.flows=1: expected traffic.driver.KEY=VALUE or traffic.vehicle.KEY=VALUE" \
  "$bin" bench --predictor cvtr --seeds 0 --set traffic.flows=1
expect_error "bench: an unknown driver key" 2 "idm.krauss_relase: unknown key" \
  "$bin" bench --predictor cvtr --seeds 0 --set traffic.driver.idm.krauss_relase=true
# bench-merge checks every stored episode against its own file's configuration and shard.
"$bin" bench --predictor cvtr --seeds 0-1 --shard 0/2 -o "$tmp/s0" >/dev/null 2>&1
"$bin" bench --predictor cvtr --seeds 0-1 --shard 1/2 -o "$tmp/s1" >/dev/null 2>&1
python3 - "$tmp" <<'PY'
import json, sys
t = sys.argv[1]
def variant(name, change):
    d = json.load(open(f"{t}/s0/bench.json"))
    change(d)
    json.dump(d, open(f"{t}/{name}.json", "w"))
variant("outcome", lambda d: d["episodes"][0].__setitem__("outcome", "flew"))
variant("time", lambda d: d["episodes"][0].__setitem__("time_s", -5))
variant("seed", lambda d: d["episodes"][0].__setitem__("seed", 999))
variant("shard", lambda d: d["config"].__setitem__("shard", [1, 2]))
PY
expect_error "calibrate --set: a key that is not traffic's or world's" 1 "calibrate sets traffic and world values only" \
  "$bin" calibrate --flows 1 --set replan_every=3
expect_error "calibrate --set: unknown driver key" 2 "idm.time_headwy_s: unknown key" \
  "$bin" calibrate --flows 1 --set traffic.driver.idm.time_headwy_s=1
expect_error "calibrate --set: out of range" 2 "idm.time_headway_s: expected a number in [0.1, 5], got 99" \
  "$bin" calibrate --flows 1 --set traffic.driver.idm.time_headway_s=99
expect_error "perf sim --set: not a driver value" 2 "perf sim takes traffic.driver.KEY=VALUE only" \
  "$bin" perf sim --steps 1 --set replan_every=3
expect_error "perf sim --set: unknown driver key" 2 "idm.krauss_safe_sped: unknown key" \
  "$bin" perf sim --steps 1 --set traffic.driver.idm.krauss_safe_sped=true
expect_error "calibrate --sumo-files without --sumo" 1 "--sumo-files needs --sumo" \
  "$bin" calibrate --flows 1 --sumo-files "$tmp/sf"
expect_error "calibrate --against: other flow sets than the stored run's" 1 "sumo-overtake.json: SUMO ran flow sets 0 to 99 (\"flows\": 100, \"seed\": 0), this run 0 to 4: run with --flows 100 --seed 0" \
  "$bin" calibrate "$scenario" --flows 5 --against "$(dirname "$0")/../../calibration"
expect_error "calibrate --against: a --set that changes SUMO's input" 1 "sumo-overtake.json: SUMO ran other input than this run would give it" \
  "$bin" calibrate "$scenario" --against "$(dirname "$0")/../../calibration" --set traffic.driver.idm.min_gap_m=3
expect_error "bench-merge: unknown outcome" 1 'outcome.json: episodes[0].outcome: expected reached_goal, collision, off_road or timeout, got "flew"' \
  "$bin" bench-merge "$tmp/outcome.json" "$tmp/s1/bench.json" -o "$tmp/m1"
expect_error "bench-merge: negative time" 1 "time.json: episodes[0].time_s: expected steps x a step" \
  "$bin" bench-merge "$tmp/time.json" "$tmp/s1/bench.json" -o "$tmp/m2"
expect_error "bench-merge: foreign seed" 1 "seed.json: episodes[0].seed: 999 is not one of this benchmark's seeds" \
  "$bin" bench-merge "$tmp/seed.json" "$tmp/s1/bench.json" -o "$tmp/m3"
expect_error "bench-merge: shard field contradicting the episodes" 1 "does not belong to shard 1/2" \
  "$bin" bench-merge "$tmp/shard.json" "$tmp/s1/bench.json" -o "$tmp/m4"
if "$bin" bench-merge "$tmp/s0/bench.json" "$tmp/s1/bench.json" -o "$tmp/m5" >/dev/null 2>&1 && [ -s "$tmp/m5/bench.md" ]; then
  echo "ok   bench-merge of two good shards"
else
  echo "FAIL bench-merge of two good shards"; fails=$((fails + 1))
fi
if ! "$bin" follow "$tmp/leader.csv" --idm v0=15,a=1.5 --scheme euler | head -1 | grep -qx "t,position,speed,gap,acceleration"; then
  echo "FAIL follow: no CSV header"; fails=$((fails + 1))
else
  echo "ok   follow prints its CSV"
fi
# CVTR: the check is about the JSON output, and it also runs in the sanitizer build (no LibTorch).
if ! "$bin" run "$scenario" --predictor cvtr --episodes 2 --json | grep -q '"success_rate"'; then
  echo "FAIL run --json"; fails=$((fails + 1))
else
  echo "ok   run --json"
fi
# One KEY=VALUE per --set: a scenario file after it is the scenario, not a second assignment.
if ! "$bin" run --set replan_every=5 "$scenario" --predictor cvtr --episodes 1 --json | grep -q '"success_rate"'; then
  echo "FAIL run --set KEY=VALUE SCENARIO"; fails=$((fails + 1))
else
  echo "ok   run --set KEY=VALUE SCENARIO"
fi

# The oracle forks the interplay world; evaluate's own inputs.
expect_error "bench --predictor oracle --world sumo" 1 "--predictor oracle forks the interplay world at every planning cycle; the sumo world's traffic is another process and cannot be forked (use --world interplay)" \
  "$bin" bench --predictor oracle --world sumo --seeds 0 -o "$tmp/b_oracle"
expect_error "run --predictor oracle --world sumo" 1 "cannot be forked (use --world interplay)" "$bin" run "$scenario" --predictor oracle --world sumo
expect_error "evaluate --predictor oracle" 1 "--predictor oracle: the oracle is always evaluated" "$bin" evaluate --predictor oracle --seeds 0
expect_error "evaluate --every 0" 2 "--every: Value 0 not in range 1 to 1000" "$bin" evaluate --every 0
expect_error "evaluate --seeds x" 1 "x" "$bin" evaluate --seeds x

# A newcomer's first contacts: an unknown command is named with the nearest ones; follow's start
# state must be two finite numbers; a scenario that is not UTF-8 is refused at its line (so --json
# output stays valid UTF-8).
expect_error "unknown command" 2 "unknown command 'frobnicate'; the nearest:" "$bin" frobnicate
expect_error "misspelt command" 2 "unknown command 'evalute'; the nearest: evaluate" "$bin" evalute
printf 't,position,speed\n0,20,10\n0.1,21,10\n' >"$tmp/lead.csv"
for start in nan,5 -inf,5 5abc,10xyz 5,nan; do
  expect_error "follow --follower-start $start" 1 "--follower-start: " "$bin" follow "$tmp/lead.csv" "--follower-start=$start"
done
printf 'name: caf\xe9\nnetwork:\n  roads: []\n' >"$tmp/latin1.yaml"
expect_error "validate --json: a Latin-1 scenario" 2 "latin1.yaml:1: not UTF-8 text: byte 0xE9 at column 10" "$bin" validate "$tmp/latin1.yaml" --json
# import-sumo: a network it cannot import, missing ego lanes, a file that is not a network; nothing
# is left behind.
nets="$(cd "$(dirname "$0")/../data/sumo-nets" && pwd)"
expect_error "import-sumo without the ego's lanes" 2 "the scenario needs the ego's start and goal: give --ego-from LANE and --ego-to LANE (road/lane or SUMO's EDGE_INDEX); lanes where routes begin: from_east/0" \
  "$bin" import-sumo "$nets/intersection.net.xml" -o "$tmp/imp.yaml"
expect_error "import-sumo: an unknown ego lane" 2 "--ego-to nowhere/0: no car lane of that name" \
  "$bin" import-sumo "$nets/intersection.net.xml" --ego-from from_south/0 --ego-to nowhere/0 -o "$tmp/imp.yaml"
expect_error "import-sumo: a goal the start cannot reach" 1 "the imported scenario does not build in interplay (nothing written): $tmp/imp.yaml:" \
  "$bin" import-sumo "$nets/intersection.net.xml" --ego-from from_south/0 --ego-to to_south/0 -o "$tmp/imp.yaml"
sed 's/type="priority"/type="traffic_light"/' "$nets/intersection.net.xml" >"$tmp/tls.net.xml"
expect_error "import-sumo: a traffic light" 2 "junction \"centre\" is of type traffic_light: traffic lights are not modelled" \
  "$bin" import-sumo "$tmp/tls.net.xml" --ego-from from_south/0 --ego-to to_west/0 -o "$tmp/imp.yaml"
expect_error "import-sumo: a scenario file given as the network" 2 "expected an XML element" \
  "$bin" import-sumo "$nets/../../../scenarios/merge.yaml" --ego-from a/0 --ego-to a/0 -o "$tmp/imp.yaml"
head -c 3000 "$nets/merge.net.xml" >"$tmp/cut.net.xml"
expect_error "import-sumo: a truncated network" 2 "cut.net.xml:" "$bin" import-sumo "$tmp/cut.net.xml" --ego-from ramp/0 --ego-to main_down/2 -o "$tmp/imp.yaml"
if [ -e "$tmp/imp.yaml" ] || [ -e "$tmp/imp.yaml.part" ]; then echo "FAIL import-sumo left a file behind"; fails=$((fails + 1)); fi
if "$bin" import-sumo "$nets/merge.net.xml" --routes "$nets/merge.rou.xml" --ego-from ramp_0 --ego-to main_down/2 -o "$tmp/imp.yaml" >/dev/null 2>&1 &&
  "$bin" validate "$tmp/imp.yaml" >/dev/null; then
  echo "ok   import-sumo: the merge imports and validates"
else
  echo "FAIL import-sumo: the merge did not import"; fails=$((fails + 1))
fi
if "$bin" >"$tmp/overview" 2>&1 && grep -q "Run and look:" "$tmp/overview" && grep -q "First steps:" "$tmp/overview"; then
  echo "ok   interplay alone: the commands in groups and the first steps"
else
  echo "FAIL interplay alone: expected exit 0 with the command groups"; cat "$tmp/overview"; fails=$((fails + 1))
fi

if [ "$fails" -ne 0 ]; then
  echo "$fails failed"
  exit 1
fi
echo "all CLI error cases passed"
