#!/usr/bin/env bash
# The HTML replay in a real browser: headless Chromium loads replays of each scenario (two
# predictors side by side on the intersection), the page's self-test (#selftest) reports no
# script error, a drawn frame that changes when stepping, and a cost panel showing the log's
# numbers. Then --video through ffmpeg. Skipped (exit 77) where Chromium is not installed.
set -u
bin="$1"
cd "$(dirname "$0")/../.."
browser=$(command -v chromium || command -v chromium-browser || true)
[ -n "$browser" ] || { echo "SKIP: chromium is not installed (scripts/setup installs Debian's chromium)"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fails=0
for sc in intersection merge overtake; do
  extra=()
  [ "$sc" = intersection ] && extra=(--compare neural)
  if ! "$bin" run "scenarios/$sc.yaml" --predictor cvtr --replay "$tmp/$sc.html" "${extra[@]}" -o "$tmp/$sc" >/dev/null 2>"$tmp/err"; then
    echo "FAIL $sc: run --replay"; cat "$tmp/err"; fails=$((fails + 1)); continue
  fi
  timeout 120 "$browser" --headless --no-sandbox --disable-gpu --virtual-time-budget=10000 --dump-dom "file://$tmp/$sc.html#selftest" \
    2>/dev/null >"$tmp/$sc.dom"
  python3 - "$tmp/$sc.dom" "$tmp/$sc/run.json" "$sc" "${#extra[@]}" <<'PY' || fails=$((fails + 1))
import html, json, re, sys
dom, run, sc, compare = open(sys.argv[1]).read(), json.load(open(sys.argv[2])), sys.argv[3], int(sys.argv[4]) > 0
m = re.search(r'<pre id="selftest"[^>]*>(.*?)</pre>', dom, re.S)
if not m or not m.group(1).strip():
    print(f"FAIL {sc}: the page did not finish its self-test"); sys.exit(1)
r = json.loads(html.unescape(m.group(1)))
steps = run["episodes"][0]["steps"]
problems = []
if r["errors"]: problems.append(f"script errors {r['errors']}")
if not r["changed"]: problems.append("stepping did not change the drawn frame")
if not r["stable"]: problems.append("drawing the same frame twice gave different pictures")
if not r["panel_ok"]: problems.append(f"the cost panel does not show the log's total {r['expected_total']}: {r['panel']}")
# The page steps through the longest of the runs side by side; the first is this run.
if r["run_frames"][0] != steps + 1: problems.append(f"{r['run_frames'][0]} frames for an episode of {steps} steps")
if r["frames"] != max(r["run_frames"]): problems.append(f"{r['frames']} frames for runs of {r['run_frames']} frames")
if r["runs"] != (2 if compare else 1): problems.append(f"{r['runs']} runs side by side")
if r["plans"] < 1: problems.append("no planning cycle")
if problems:
    print(f"FAIL {sc}: " + "; ".join(problems)); sys.exit(1)
print(f"ok   {sc}: {r['frames']} frames, {r['plans']} planning cycles, {r['runs']} run(s), cost panel total {r['expected_total']}, no script error")
PY
done
if command -v ffmpeg >/dev/null 2>&1; then
  if "$bin" run scenarios/overtake.yaml --predictor cvtr --video "$tmp/o.gif" --frame-every 10 >/dev/null 2>"$tmp/err" && [ -s "$tmp/o.gif" ]; then
    echo "ok   --video writes a GIF through ffmpeg"
  else
    echo "FAIL --video"; cat "$tmp/err"; fails=$((fails + 1))
  fi
else
  echo "skip --video: ffmpeg is not installed"
fi
"$bin" run scenarios/overtake.yaml --predictor cvtr --video "$tmp/o.avi" >/dev/null 2>"$tmp/err"
[ $? -ne 0 ] && grep -q "expected a .mp4, .webm or .gif" "$tmp/err" && echo "ok   --video with another extension is an error" \
  || { echo "FAIL --video .avi"; cat "$tmp/err"; fails=$((fails + 1)); }
[ "$fails" -eq 0 ] && echo "replay: all checks passed"
exit $((fails > 0))
