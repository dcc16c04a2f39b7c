#!/usr/bin/env bash
# docs/tutorial.md works as written: its ```sh blocks run in order in an empty folder with
# interplay on PATH and the repository's scenarios/ beside it. The SUMO block runs where netconvert
# is installed (else it is reported as not run).
set -u
bin="$1"
root="$(cd "$(dirname "$0")/../.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin" "$tmp/work"
ln -s "$bin" "$tmp/bin/interplay"
ln -s "$root/scenarios" "$tmp/work/scenarios"
export PATH="$tmp/bin:$PATH"
# Split the tutorial into its sh blocks.
awk -v dir="$tmp" '/^```sh$/ {n++; f=sprintf("%s/block%02d.sh", dir, n); inb=1; next} /^```$/ {inb=0; next} inb {print > f}' "$root/docs/tutorial.md"
fails=0
for b in "$tmp"/block*.sh; do
  name=$(basename "$b" .sh)
  if grep -q "export-sumo" "$b" && ! command -v netconvert >/dev/null; then
    echo "not run: $name needs SUMO's netconvert (apt-get install sumo)"
    continue
  fi
  if (cd "$tmp/work" && bash -e "$b") >"$tmp/$name.out" 2>&1; then
    echo "ok   $name: $(head -1 "$b")"
  else
    echo "FAIL $name:"; cat "$b"; tail -20 "$tmp/$name.out"; fails=$((fails + 1))
  fi
done
for f in t_junction.png t_junction.html t_junction_step60.png bench_t/episodes.csv train_t/model.ipred; do
  [ -s "$tmp/work/$f" ] || { echo "FAIL the tutorial did not make $f"; fails=$((fails + 1)); }
done
[ "$fails" -eq 0 ] && echo "PASS" || exit 1
