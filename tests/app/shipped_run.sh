#!/usr/bin/env bash
# A shipped experiment reproduces itself: shipped_run.sh BIN CONFIG RESULTS MODELS [docs]
#   CONFIG   the experiment configuration (configs/paper.yaml)
#   RESULTS  its results without weights (interplay experiment CONFIG -o RUN --export-results
#            RESULTS, then --report-only there: docs/results/paper)
#   MODELS   what --ship wrote (models/: the files and cards.json)
# Checks, all byte for byte:
#   1. --report-only on a copy of RESULTS without its report writes the same tables, training.md
#      and shipping.md as the ones stored;
#   2. the seed each card names is the seed shipping.md's rule picks, and the file's sha256 is the card's;
#   3. each shipped file, benched with its run's bench jobs on the first test set in the interplay
#      world (the same command with the shipped file in place of the run's), gives the stored
#      episodes (outcome, time, steps, reason and the episode log's hash); CVTR's jobs too. The
#      SUMO world and the extra test set are not rerun here (the same code path, 5x the time);
#   4. with `docs`: the README's headline table is a block generated from RESULTS/headline.md and
#      docs/results.md has blocks from RESULTS' table1.md and table2.md, each holding its file
#      verbatim (scripts/splice-generated --check).
# The kernels compute the same bits on every CPU, kernel set and thread count (the numerics test).
set -u
bin="$1" config="$2" results="$3" models="$4" docs="${5:-}"
cd "$(dirname "$0")/../.."
source tests/app/lib.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
ok() { echo "ok   $1"; }
bad() { echo "FAIL $1"; fails=$((fails + 1)); }
for f in "$config" "$results/table1.md" "$results/shipping.json" "$models/cards.json"; do
  [ -e "$f" ] || { echo "FAIL $f is missing"; exit 1; }
done
# 1. The report again from the stored results.
cp -r "$results" "$tmp/r"
report=(headline.md findings.md table1.md table2.md training.md shipping.md shipping.json)
for f in "$results"/table*.md; do
  n=$(basename "$f")
  [[ " ${report[*]} " == *" $n "* ]] || report+=("$n")
done
find "$tmp/r" -maxdepth 1 -type f \( -name 'headline.*' -o -name 'findings.*' -o -name 'table*' -o -name 'fig*' -o -name 'training.*' -o -name 'shipping.*' \) -delete
"$bin" experiment "$config" -o "$tmp/r" --report-only >"$tmp/report.out" 2>&1 || { bad "--report-only on the stored results"; tail -n 20 "$tmp/report.out"; }
for n in "${report[@]}"; do
  if cmp -s "$results/$n" "$tmp/r/$n"; then ok "$n written again byte for byte"; else bad "$n differs:"; diff "$results/$n" "$tmp/r/$n" | head -n 20; fi
done
# 2 and 3. Each shipped file: its seed, its hash, its episodes.
"$bin" experiment "$config" -o "$results" --dry-run --json >"$tmp/plan.json" 2>"$tmp/plan.err" || { bad "the plan"; cat "$tmp/plan.err"; }
python3 - "$models" "$results" "$tmp/plan.json" >"$tmp/benches" <<'EOF' || bad "reading the cards and the plan"
import json, sys, os
models, results, plan = sys.argv[1], sys.argv[2], json.load(open(sys.argv[3]))
cards = json.load(open(os.path.join(models, "cards.json")))
chosen = {c["method"]: c["shipped_seed"] for c in json.load(open(os.path.join(results, "shipping.json")))}
jobs = {j["id"]: j["args"] for j in plan["jobs"]}
print("cards", len(cards))
for c in cards:
    m, seed = c["method"], c["seed"]
    print("seed", m, seed, chosen.get(m), os.path.join(models, c["file"]), c["sha256"])
    for tag, f in (("seed%d" % seed, os.path.join(models, c["file"])), ):
        shards = sorted(k for k in jobs if k.startswith("bench/%s-%s/shard" % (m, tag)))
        for k in shards:
            args = jobs[k]
            i = args.index("--model") if "--model" in args else args.index("--policy")
            args[i + 1] = f
            print("bench", m + "-" + tag, json.dumps(args))
for k in sorted(k for k in jobs if k.startswith("bench/cvtr-fixed/shard")):
    print("bench", "cvtr-fixed", json.dumps(jobs[k]))
EOF
grep -q "^cards [1-9]" "$tmp/benches" || bad "the cards name no shipped file"
while read -r kind m seed chosen file sha; do
  [ "$seed" = "$chosen" ] && ok "$m: the card's seed $seed is the rule's" || bad "$m: the card ships seed $seed, shipping.json's rule $chosen"
  [ "$(sha256sum "$file" | cut -d' ' -f1)" = "$sha" ] && ok "$m: $file has the card's sha256" || bad "$m: $file's sha256 is not the card's"
done < <(grep '^seed ' "$tmp/benches")
k=0
while read -r kind run args; do
  k=$((k + 1))
  mapfile -t a < <(python3 -c 'import json,sys; a=json.loads(sys.argv[1]); i=a.index("-o"); a[i+1]=sys.argv[2]; print("\n".join(a))' "$args" "$tmp/b$k")
  if ! "$bin" "${a[@]}" >"$tmp/b$k.out" 2>&1; then bad "$run: the bench failed"; tail -n 5 "$tmp/b$k.out"; continue; fi
  tail -n +2 "$tmp/b$k/episodes.csv" | cut -d, -f1,3- >>"$tmp/$run.got"
done < <(grep '^bench ' "$tmp/benches")
for run in $(grep '^bench ' "$tmp/benches" | cut -d' ' -f2 | sort -u); do
  if cmp -s <(tail -n +2 "$results/bench/$run/episodes.csv" | cut -d, -f1,3- | sort) <(sort "$tmp/$run.got"); then
    ok "$run: the shipped file's episodes are the stored ones ($(wc -l <"$tmp/$run.got") episodes)"
  else
    bad "$run: the episodes differ from $results/bench/$run/episodes.csv:"
    diff <(tail -n +2 "$results/bench/$run/episodes.csv" | cut -d, -f1,3- | sort) <(sort "$tmp/$run.got") | head -n 10
  fi
done
# 4. The docs hold the tables, as blocks generated from these files.
if [ "$docs" = docs ]; then
  docs_hold_blocks "$results" README.md:headline docs/results.md:findings docs/results.md:table1 docs/results.md:table2
fi
[ "$fails" -eq 0 ] && echo "shipped run: reproduced"
exit $((fails > 0))
