#!/usr/bin/env bash
# The generalization table is reproduced: `interplay experiment configs/generalization.yaml` (the
# shipped models and policies, CVTR and the rule-based ego on the five new scenarios, seeds 0-49;
# nothing trained) writes docs/results/generalization/table_generalization.md byte for byte,
# docs/results.md holds it verbatim and the README's generalization table every overall figure.
set -u
bin="$1"
cd "$(dirname "$0")/../.."
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
"$bin" experiment configs/generalization.yaml -o "$tmp/g" >"$tmp/out" 2>"$tmp/err" || {
  echo "FAIL the generalization experiment did not run"; cat "$tmp/err"; tail -n 20 "$tmp"/g/logs/*.log; exit 1
}
want=docs/results/generalization/table_generalization.md
if cmp -s "$tmp/g/table_generalization.md" "$want"; then
  echo "ok   table_generalization.md equals $want"
else
  echo "FAIL table_generalization.md differs from $want:"; diff "$want" "$tmp/g/table_generalization.md"; fails=$((fails + 1))
fi
results=$(cat docs/results.md)
readme=$(cat README.md)
table=$(cat "$want")
if [[ "$results" == *"$table"* ]]; then echo "ok   docs/results.md holds it"; else echo "FAIL docs/results.md does not hold $want verbatim"; fails=$((fails + 1)); fi
while IFS= read -r overall; do
  if [[ "$readme" == *"| $overall |"* ]]; then echo "ok   the README has $overall"; else echo "FAIL the README's generalization table lacks $overall"; fails=$((fails + 1)); fi
done < <(grep '(interplay, ' "$want" | sed -E 's/.*\*\*([^*]+)\*\* \|$/\1/')
[ "$fails" -eq 0 ] && echo "PASS" || exit 1
