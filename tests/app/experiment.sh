#!/usr/bin/env bash
# interplay experiment end to end on a tiny configuration: the jobs run, the tables and figures
# appear, a second run redoes nothing and gives the same tables, the Slurm scripts are written, a
# bad configuration is one clear line.
set -u
bin="$1"
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
source tests/app/lib.sh
fails=0
"$bin" experiment tests/app/experiment-tiny.yaml -o "$tmp/e" >"$tmp/out" 2>"$tmp/err"
rc=$?
check "the experiment runs (exit $rc)" [ "$rc" -eq 0 ]
[ "$rc" -eq 0 ] || { cat "$tmp/err"; tail -n 20 "$tmp"/e/logs/*.log 2>/dev/null; }
for f in table1.md table1.json table1.csv table2.md table2.json table2.csv fig5a.svg fig5a.png fig5a_steps.png fig5b.png fig5c.svg fig5c.png; do
  check "writes $f" [ -s "$tmp/e/$f" ]
done
for f in fig6.md fig6_intersection_pass.png fig6_intersection_yield.png; do check "writes $f" [ -s "$tmp/e/$f" ]; done
check "table 1 has PPO and ours with their runs" grep -q "PPO (interplay, 2 runs)" "$tmp/e/table1.md"
check "table 2 has CVTR" grep -q "w/ CVTR (interplay, 1 run)" "$tmp/e/table2.md"
check "headline.md: a row per method with its runs and overall success on the test seeds" grep -qE "^\| Ours \| 2 \| [0-9.]+ % \[[0-9]+, [0-9]+\] \|$" "$tmp/e/headline.md"
check "headline.md: CVTR with one run, PPO with two" grep -qE "~\| w/ CVTR \| 1 \|.*~\| PPO \| 2 \|" <(tr '\n' '~' <"$tmp/e/headline.md")
check "headline.md: no paper column beside scenarios that are not the paper's three" grep -qx "| Method | runs | seeds 0-1 |" "$tmp/e/headline.md"
check "findings.md: ours minus CVTR and PPO, in points with an interval" grep -qE "^\| PPO \| [+-][0-9.]+ \[[+-][0-9.]+, [+-][0-9.]+\] \|$" "$tmp/e/findings.md"
check "findings.md: CVTR taken as fixed beside ours' two runs" grep -qE "^\| w/ CVTR \| [+-][0-9.]+ \[" "$tmp/e/findings.md"
check "intervals across training runs are said to be" grep -q "t interval across the training runs" "$tmp/e/table1.md"
check "writes training.md and training.json" [ -s "$tmp/e/training.md" -a -s "$tmp/e/training.json" ]
check "training.md: each run, done, with its length" grep -q "^| Ours, seed2 | done | 3 of 3 |" "$tmp/e/training.md"
check "training.md: the RL runs' budget" grep -qE "^\| PPO, seed1 \| done \| [0-9]+ \| 3[0-9][0-9] of 300 \|" "$tmp/e/training.md"
commit=$("$bin" --version | sed -n 's/^interplay [^ ]* (commit \(.*\))$/\1/p')
check "--version names the commit ($commit)" [ -n "$commit" ]
check "training.md: the code of each run's sitting" grep -qF "| $commit |" "$tmp/e/training.md"
check "training.md: the sitting's wall time from the job log" grep -qE "^\| Ours, seed1 \|.* s = [0-9.]+ h \(1\) \| " "$tmp/e/training.md"
check "writes shipping.md: each trained method's seeds and the one shipped" grep -qE "^\| PPO \| .*seed 2: .* \| [12] \|$" "$tmp/e/shipping.md"
# Shipping (the rule's seed, its logs, generated cards) and the results without weights, from which
# --report-only writes the same tables; tests/app/shipped_run.sh checks the pair as the README's
# shipped_tables test checks the retrain's.
"$bin" experiment tests/app/experiment-tiny.yaml -o "$tmp/e" --ship "$tmp/ship" --export-results "$tmp/res" >"$tmp/ship.out" 2>&1
check "--ship and --export-results (exit $?)" [ -s "$tmp/ship/cards.md" -a -s "$tmp/ship/interplay.ipred" -a -s "$tmp/ship/rl/ppo.policy.pt" -a -s "$tmp/ship/rl/ppo.rl_log.csv" ]
check "the card names the file's sha256" grep -qF "$(sha256sum "$tmp/ship/interplay.ipred" | cut -d' ' -f1)" "$tmp/ship/cards.md"
check "the export holds no weights, buffers or checkpoints" [ -z "$(find "$tmp/res" -name '*.ipred' -o -name '*.pt' -o -name buffer.bin -o -name checkpoint)" ]
"$bin" experiment tests/app/experiment-tiny.yaml -o "$tmp/e" --export-results "$tmp/res" >/dev/null 2>"$tmp/ship.err"
check "a second export into a folder that is not empty is refused" grep -q "is not empty" "$tmp/ship.err"
"$bin" experiment tests/app/experiment-tiny.yaml -o "$tmp/res" --report-only >/dev/null 2>&1
check "the export's report: the same tables" cmp -s "$tmp/e/table1.md" "$tmp/res/table1.md"
check "  and no Figure 6 (no weights there)" [ ! -e "$tmp/res/fig6.md" ]
bash tests/app/shipped_run.sh "$bin" tests/app/experiment-tiny.yaml "$tmp/res" "$tmp/ship" >"$tmp/shipped_run.out" 2>&1
check "shipped_run.sh: the shipped files and the stored results agree" [ $? -eq 0 ]
grep FAIL "$tmp/shipped_run.out"
sed -i '0,/reached_goal/s//collision/' "$tmp/res/bench/ours-seed1/episodes.csv"
bash tests/app/shipped_run.sh "$bin" tests/app/experiment-tiny.yaml "$tmp/res" "$tmp/ship" >"$tmp/shipped_run2.out" 2>&1
check "shipped_run.sh: a stored episode that differs fails it" grep -q "^FAIL ours-seed1: the episodes differ" "$tmp/shipped_run2.out"
cp "$tmp/e/table1.json" "$tmp/t1.json"
"$bin" experiment tests/app/experiment-tiny.yaml -o "$tmp/e" >"$tmp/out2" 2>"$tmp/err2"
check "a second run redoes no job" [ ! -s "$tmp/err2" ]
check "and gives the same tables" cmp -s "$tmp/t1.json" "$tmp/e/table1.json"
"$bin" experiment tests/app/experiment-tiny.yaml -o "$tmp/s" --emit-slurm "$tmp/slurm" >/dev/null 2>&1
for f in train.sbatch bench.sbatch merge.sbatch report.sbatch submit.sh; do check "slurm: $f" [ -s "$tmp/slurm/$f" ]; done
check "slurm: the train array has 4 tasks" grep -q "^#SBATCH --array=0-3$" "$tmp/slurm/train.sbatch"
check "slurm: the bench array has 10 tasks" grep -q "^#SBATCH --array=0-9$" "$tmp/slurm/bench.sbatch"
bash -n "$tmp/slurm/train.sbatch" && bash -n "$tmp/slurm/submit.sh"
check "slurm: the scripts parse" [ $? -eq 0 ]
printf 'training_seeds: [1]\nours: {enabeld: true}\n' >"$tmp/bad.yaml"
"$bin" experiment "$tmp/bad.yaml" -o "$tmp/b" >/dev/null 2>"$tmp/err3"
rc=$?
check "a bad key: exit 2, one line naming it" [ "$rc" -eq 2 -a "$(wc -l <"$tmp/err3")" -eq 1 ]
grep -q "bad.yaml:2: ours.enabeld: unknown key" "$tmp/err3" || { echo "FAIL the error names file, line and key"; cat "$tmp/err3"; fails=$((fails + 1)); }
printf 'threads: many\n' >"$tmp/badtrain.yaml"
printf 'training_seeds: [1]\nsac: {config: %s}\n' "$tmp/badtrain.yaml" >"$tmp/badcfg.yaml"
"$bin" experiment "$tmp/badcfg.yaml" -o "$tmp/c" --dry-run >/dev/null 2>"$tmp/err4"
rc=$?
check "a bad training configuration fails when planned (exit $rc)" [ "$rc" -ne 0 -a "$(wc -l <"$tmp/err4")" -eq 1 ]
grep -q "badtrain.yaml:1: threads" "$tmp/err4" || { echo "FAIL the error names the training file, line and key"; cat "$tmp/err4"; fails=$((fails + 1)); }
printf 'ppo: {fixed: %s}\n' "$tmp/none.pt" >"$tmp/badfixed.yaml"
"$bin" experiment "$tmp/badfixed.yaml" -o "$tmp/d" --dry-run >/dev/null 2>"$tmp/err5"
check "a missing fixed policy fails when planned" grep -q "ppo.fixed: $tmp/none.pt: no such file" "$tmp/err5"
for f in configs/paper.yaml configs/paper-seed1.yaml configs/experiment-shipped.yaml; do
  "$bin" experiment "$f" -o "$tmp/p" --dry-run >/dev/null 2>"$tmp/err6"
  check "the shipped $f plans" [ $? -eq 0 ]
done
# Trainings are planned seed by seed across methods (a cut run has every method's first seeds).
"$bin" experiment configs/paper.yaml -o "$tmp/p" --dry-run >"$tmp/paperplan" 2>&1
check "trainings seed by seed: every method's seed 1 before any seed 2" \
  [ "$(grep '^todo train/' "$tmp/paperplan" | head -6 | grep -c -- '-seed1 ')" -eq 6 -a "$(grep '^todo train/' "$tmp/paperplan" | sed -n 7p | grep -c -- '-seed2 ')" -eq 1 ]
# A second test set and the SUMO world beside: their own bench jobs (the SUMO ones with --world sumo,
# nothing trained again) and their own rows; the oracle and the counterfactual method are planned
# as asked (the oracle never in the SUMO world).
printf 'scenarios: [scenarios/overtake.yaml]\ntest_seeds: "0-1"\nextra_test_seeds: "50-51"\ntraining_seeds: [1]\ntrain_episodes: 3\ncvtr: true\ncvtr_also_sumo: true\noracle: true\nours: {config: tests/app/experiment-train.yaml, also_sumo: true}\ncounterfactual: {enabled: true, config: tests/app/experiment-train.yaml}\nno_interaction: {enabled: false}\nno_exploration: {enabled: false}\nppo: {enabled: false}\nsac: {enabled: false}\ntd3: {enabled: false}\n' >"$tmp/more.yaml"
"$bin" experiment "$tmp/more.yaml" -o "$tmp/m" --dry-run >"$tmp/plan" 2>&1
check "extra test seeds and also_sumo plan their benches" grep -q "bench/ours_sumo_seeds50-51-seed1/shard0 .*--model $tmp/m/train/ours-seed1/model.ipred --seeds 50-51 --shard 0/1 --world sumo" "$tmp/plan"
check "the CVTR row in both worlds on both test sets" [ "$(grep -c '^todo bench/cvtr' "$tmp/plan")" -eq 4 ]
check "the oracle on both test sets, never in the SUMO world" [ "$(grep -c '^todo bench/oracle' "$tmp/plan")" -eq 2 -a "$(grep '^todo bench/oracle' "$tmp/plan" | grep -c -- '--world')" -eq 0 ]
check "the counterfactual method trains with --counterfactual 1" grep -q "train/counterfactual-seed1 .*--counterfactual 1" "$tmp/plan"
check "nothing trained twice" [ "$(grep -c '^todo train/' "$tmp/plan")" -eq 2 ]
# Stopped with SIGINT (or SIGTERM): the running training saves its checkpoint and is not marked
# done; the next run continues it, its log appended.
printf 'scenarios: [scenarios/overtake.yaml]\ntest_seeds: "0"\ntraining_seeds: [1]\ntrain_episodes: 1000\ncvtr: false\nours: {config: tests/app/experiment-train.yaml}\nno_interaction: {enabled: false}\nno_exploration: {enabled: false}\nppo: {enabled: false}\nsac: {enabled: false}\ntd3: {enabled: false}\n' >"$tmp/long.yaml"
stop_experiment() {  # signal, lines of the training's planner log to wait for
  "$bin" experiment "$tmp/long.yaml" -o "$tmp/l" >"$tmp/out7" 2>&1 &
  local pid=$! waited=0
  while [ "$(cat "$tmp/l/train/ours-seed1/planner_log.csv" 2>/dev/null | wc -l)" -lt "$2" ] && [ "$waited" -lt 600 ] && kill -0 "$pid" 2>/dev/null; do
    sleep 0.05
    waited=$((waited + 1))
  done
  [ -n "${3:-}" ] && "$3"
  kill -s "$1" "$pid"
  wait "$pid"
}
stop_experiment INT 3
rc=$?
check "SIGINT stops the experiment (exit $rc)" [ "$rc" -eq 130 ]
check "and says how to continue" grep -q "run the same command again to continue" "$tmp/out7"
check "the stopped training is not marked done" [ ! -e "$tmp/l/train/ours-seed1/.experiment-done" ]
check "it saved its checkpoint" [ -e "$tmp/l/train/ours-seed1/checkpoint/state.json" ]
n=$(wc -l <"$tmp/l/train/ours-seed1/planner_log.csv")
"$bin" experiment "$tmp/long.yaml" -o "$tmp/l" --status >"$tmp/st1" 2>&1
check "--status: the stopped run, its episodes and sitting" grep -qE "^\| Ours, seed1 \| stopped \| $((n - 1)) of 1000 \|.*\(1\) \| " "$tmp/st1"
# While it runs: --status says so, and a second experiment or training in the folder is refused.
during_second_sitting() {
  "$bin" experiment "$tmp/long.yaml" -o "$tmp/l" --status >"$tmp/st2" 2>&1
  "$bin" experiment "$tmp/long.yaml" -o "$tmp/l" >"$tmp/twice" 2>&1
  echo "exit $?" >>"$tmp/twice"
  "$bin" train --resume "$tmp/l/train/ours-seed1" >"$tmp/twice-train" 2>&1
  echo "exit $?" >>"$tmp/twice-train"
}
stop_experiment TERM $((n + 1)) during_second_sitting
rc=$?
check "SIGTERM stops the resumed run too (exit $rc)" [ "$rc" -eq 143 ]
check "the job's log keeps both sittings" [ "$(grep -c "interrupted, checkpoint saved" "$tmp/l/logs/train_ours-seed1.log")" -eq 2 ]
check "--status shows the running training" grep -q "^| Ours, seed1 | running |" "$tmp/st2"
check "a second experiment in the folder is refused" grep -q "an interplay experiment is already running in this folder (process [0-9]*)" "$tmp/twice"
check "  with a non-zero exit" grep -qv "^exit 0$" <(tail -n 1 "$tmp/twice")
check "a second training of the run is refused" grep -q "ours-seed1: a training is already running in this folder" "$tmp/twice-train"
"$bin" experiment "$tmp/long.yaml" -o "$tmp/l" --status --json >"$tmp/st3" 2>&1
check "--status --json: both sittings' wall time" python3 -c "import json,sys; t=json.load(open(sys.argv[1]))['training'][0]; sys.exit(not (t['sittings_logged'] == 2 and t['wall_s'] > 0 and t['status'] == 'stopped'))" "$tmp/st3"
# A method's bench starts once its own training is done, not after every training: with --jobs 2
# the CVTR row (nothing to train) is benched while ours still trains, and --report-only then writes
# the tables with what is benched, naming what is not.
sed 's/^cvtr: false$/cvtr: true/' "$tmp/long.yaml" >"$tmp/long2.yaml"
"$bin" experiment "$tmp/long2.yaml" -o "$tmp/m" --jobs 2 >"$tmp/out8" 2>&1 &
pid=$!
waited=0
while [ ! -e "$tmp/m/bench/cvtr-fixed/.experiment-done" ] && [ "$waited" -lt 1200 ] && kill -0 "$pid" 2>/dev/null; do
  sleep 0.05
  waited=$((waited + 1))
done
check "CVTR is benched and merged while ours trains" [ -e "$tmp/m/bench/cvtr-fixed/.experiment-done" -a ! -e "$tmp/m/train/ours-seed1/.experiment-done" ]
"$bin" experiment "$tmp/long2.yaml" -o "$tmp/m" --report-only >"$tmp/out9" 2>&1
check "--report-only meanwhile: exit 0" [ $? -eq 0 ]
check "  table 2 has the CVTR row" grep -q "^| w/ CVTR (interplay, 1 run) |" "$tmp/m/table2.md"
check "  and names what is not benched yet" grep -q "Not benched yet, so not in the tables: Ours." "$tmp/m/table2.md"
check "  no Figure 6 from a model still in training" [ ! -e "$tmp/m/fig6.md" ]
kill -INT "$pid"
wait "$pid"
rc=$?
check "and the run stops as before (exit $rc)" [ "$rc" -eq 130 ]
[ "$fails" -eq 0 ] && echo "experiment: all checks passed"
exit $((fails > 0))
