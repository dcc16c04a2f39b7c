#!/usr/bin/env bash
# The generalization table is reproduced: `interplay experiment configs/generalization.yaml` (the
# shipped models and policies, CVTR and the rule-based ego on the five new scenarios, seeds 0-49;
# nothing trained) writes docs/results/generalization/table_generalization.md and headline.md byte
# for byte, and docs/results.md and the README hold them as blocks generated from those files.
set -u
bin="$1"
cd "$(dirname "$0")/../.."
source tests/app/lib.sh
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
"$bin" experiment configs/generalization.yaml -o "$tmp/g" >"$tmp/out" 2>"$tmp/err" || {
  echo "FAIL the generalization experiment did not run"; cat "$tmp/err"; tail -n 20 "$tmp"/g/logs/*.log; exit 1
}
for t in table_generalization headline findings; do
  want=docs/results/generalization/$t.md
  if cmp -s "$tmp/g/$t.md" "$want"; then
    echo "ok   $t.md equals $want"
  else
    echo "FAIL $t.md differs from $want:"; diff "$want" "$tmp/g/$t.md"; fails=$((fails + 1))
  fi
done
docs_hold_blocks docs/results/generalization README.md:headline docs/results.md:table_generalization docs/results.md:findings
[ "$fails" -eq 0 ] && echo "PASS" || exit 1
