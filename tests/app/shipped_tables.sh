#!/usr/bin/env bash
# The shipped models and policies reproduce the README's Tables 1 and 2 exactly:
# `interplay experiment configs/experiment-shipped.yaml` (every shipped model and policy as a fixed
# method, CVTR, seeds 0-49; benches only, nothing trained) must write docs/results/table{1,2}.md
# byte for byte, and the README must hold those tables verbatim.
# The tables were measured with the AVX-512 kernels; the portable ones round differently, so on a
# CPU without AVX-512 (or with INTERPLAY_KERNELS=portable) the comparison is skipped (exit 77).
set -u
bin="$1"
cd "$(dirname "$0")/../.."
flags=$(grep -m1 '^flags' /proc/cpuinfo 2>/dev/null)
for f in avx512f avx512vl avx512dq; do
  case " $flags " in *" $f "*) ;; *) echo "SKIPPED: this CPU has no $f; the stored tables come from the AVX-512 kernels"; exit 77 ;; esac
done
if [ "${INTERPLAY_KERNELS:-}" = portable ]; then echo "SKIPPED: INTERPLAY_KERNELS=portable; the stored tables come from the AVX-512 kernels"; exit 77; fi
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
"$bin" experiment configs/experiment-shipped.yaml -o "$tmp/e" >"$tmp/out" 2>"$tmp/err" || {
  echo "FAIL the shipped experiment did not run"; cat "$tmp/err"; tail -n 20 "$tmp"/e/logs/*.log; exit 1
}
readme=$(cat README.md)
for t in table1 table2; do
  if cmp -s "$tmp/e/$t.md" "docs/results/$t.md"; then
    echo "ok   $t.md equals docs/results/$t.md"
  else
    echo "FAIL $t.md differs from docs/results/$t.md:"; diff "docs/results/$t.md" "$tmp/e/$t.md"; fails=$((fails + 1))
  fi
  table=$(cat "docs/results/$t.md")
  if [[ "$readme" == *"$table"* ]]; then
    echo "ok   the README holds docs/results/$t.md"
  else
    echo "FAIL the README does not hold docs/results/$t.md verbatim"; fails=$((fails + 1))
  fi
done
[ "$fails" -eq 0 ] && echo "shipped tables: reproduced"
exit $((fails > 0))
