#!/usr/bin/env bash
# The shipped models and policies reproduce the README's Tables 1 and 2 exactly:
# `interplay experiment configs/experiment-shipped.yaml` (every shipped model and policy as a fixed
# method, CVTR, seeds 0-49; benches only, nothing trained) must write docs/results/table{1,2}.md
# and headline.md byte for byte, and docs/results.md and the README must hold them as blocks
# generated from those files (scripts/splice-generated --check).
# The kernels compute the same bits on every CPU, kernel set and thread count (the numerics test),
# so this runs on any x86-64 CPU: on the fastest kernel set it supports, the scalar one if nothing
# faster exists (much slower, but the same tables).
set -u
bin="$1"
cd "$(dirname "$0")/../.."
source tests/app/lib.sh
echo "kernel sets: $("$bin" config --kernels | head -2 | tr '\n' ';')"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
"$bin" experiment configs/experiment-shipped.yaml -o "$tmp/e" >"$tmp/out" 2>"$tmp/err" || {
  echo "FAIL the shipped experiment did not run"; cat "$tmp/err"; tail -n 20 "$tmp"/e/logs/*.log; exit 1
}
for t in headline findings table1 table2; do
  if cmp -s "$tmp/e/$t.md" "docs/results/$t.md"; then
    echo "ok   $t.md equals docs/results/$t.md"
  else
    echo "FAIL $t.md differs from docs/results/$t.md:"; diff "docs/results/$t.md" "$tmp/e/$t.md"; fails=$((fails + 1))
  fi
done
docs_hold_blocks docs/results README.md:headline docs/results.md:findings docs/results.md:table1 docs/results.md:table2
[ "$fails" -eq 0 ] && echo "shipped tables: reproduced"
exit $((fails > 0))
