#!/usr/bin/env bash
# One numerics, end to end: a short bench of the shipped model and the shipped SAC policy (merge,
# seeds 0-1) writes the same episodes.csv (outcomes, times and every episode's log hash) with every
# kernel set this CPU runs, on 1 and 2 workers, and it is the one whose SHA-256 is stored in
# tests/app/numerics_bench.sha256. After a deliberate change of the numerics, write the new digest
# there (the commit says why):
#   build/bin/interplay bench scenarios/merge.yaml --model models/interplay.ipred \
#     --policy models/rl/sac.policy.pt --seeds 0-1 -o /tmp/b && sha256sum < /tmp/b/episodes.csv
# The scalar set is the slow fallback (about 2 s per planning cycle here): most of this test's time.
set -u
bin="$1"
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
expected=$(cut -d' ' -f1 tests/app/numerics_bench.sha256)
sets=$("$bin" config --kernels --json | python3 -c 'import json, sys; print(" ".join(json.load(sys.stdin)["kernels"]["supported"]))') || {
  echo "FAIL interplay config --kernels --json"; exit 1; }
fails=0
for set in $sets; do
  for workers in 1 2; do
    out="$tmp/$set-$workers"
    if ! INTERPLAY_KERNELS=$set "$bin" bench scenarios/merge.yaml --model models/interplay.ipred --policy models/rl/sac.policy.pt \
        --seeds 0-1 --workers "$workers" -o "$out" >"$out.log" 2>&1; then
      echo "FAIL the bench with INTERPLAY_KERNELS=$set --workers $workers did not run:"; cat "$out.log"; fails=$((fails + 1)); continue
    fi
    got=$(sha256sum < "$out/episodes.csv" | cut -d' ' -f1)
    if [ "$got" = "$expected" ]; then
      echo "ok   $set, $workers worker(s): episodes.csv has the stored digest"
    else
      echo "FAIL $set, $workers worker(s): episodes.csv has digest $got, the stored one is $expected:"; cat "$out/episodes.csv"
      fails=$((fails + 1))
    fi
  done
done
[ "$fails" -eq 0 ] && echo "one numerics: the bench is the same on every kernel set ($sets) and worker count"
exit $((fails > 0))
