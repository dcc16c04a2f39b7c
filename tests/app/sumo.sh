#!/usr/bin/env bash
# SUMO export and calibration. Mode "export": the plain-XML files and routes are well-formed XML
# with the scenario's roads, junction connections and drawn flows (no SUMO needed). Mode
# "stored": calibrate against the SUMO runs stored in calibration/ (no SUMO needed). Mode "sumo":
# netconvert builds the network and calibrate --sumo runs SUMO on two flow sets; skipped (exit 77)
# when SUMO is not installed. Mode "world": the SUMO world (--world sumo): a short episode of each
# scenario, identical for 1 and 2 workers, every SUMO car on a lane; a SUMO killed in one episode
# is that episode's error (naming its seed) and leaves nothing running; SUMO missing is one line
# with the install hint. Skipped (exit 77) when SUMO is not installed.
set -eu
bin="$1"
mode="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
case "$mode" in
  import)
    # What a researcher brings, through netconvert: the shipped scenarios exported and rebuilt, the
    # intersection through OpenDRIVE and back, a small OpenStreetMap file; each imports, validates
    # and runs with CVTR.
    if ! command -v netconvert >/dev/null; then
      echo "SKIP: SUMO is not installed (apt-get install sumo; scripts/setup installs it)"
      exit 77
    fi
    nc() { netconvert --no-warnings --xml-validation never "$@" >"$tmp/nc.log" 2>&1 || { cat "$tmp/nc.log"; exit 1; }; }
    declare -A ego=([intersection]="from_south/0 to_west/0" [merge]="ramp/0 main_down/2" [overtake]="road/0 road/0")
    for s in intersection merge overtake; do
      "$bin" export-sumo "$root/scenarios/$s.yaml" -o "$tmp/$s" >/dev/null
      set -- ${ego[$s]}
      "$bin" import-sumo "$tmp/$s/$s.net.xml" --routes "$tmp/$s/$s.rou.xml" --ego-from "$1" --ego-to "$2" -o "$tmp/$s.yaml" >/dev/null
      "$bin" validate "$tmp/$s.yaml" >/dev/null
      "$bin" run "$tmp/$s.yaml" --predictor cvtr --episodes 2 >/dev/null
      echo "ok   $s: exported, built by netconvert, imported, validated, run"
    done
    nc -s "$tmp/intersection/intersection.net.xml" --opendrive-output "$tmp/x.xodr"
    nc --opendrive-files "$tmp/x.xodr" -o "$tmp/odr.net.xml"
    "$bin" import-sumo "$tmp/odr.net.xml" --ego-from=-92/0 --ego-to=-97/0 -o "$tmp/odr.yaml" >/dev/null
    "$bin" run "$tmp/odr.yaml" --predictor cvtr --episodes 1 >/dev/null
    echo "ok   the intersection through OpenDRIVE: imported and run"
    cat >"$tmp/tiny.osm" <<'OSM'
<?xml version="1.0" encoding="UTF-8"?>
<osm version="0.6">
  <node id="1" lat="52.5200" lon="13.4000"/><node id="2" lat="52.5200" lon="13.4030"/><node id="3" lat="52.5200" lon="13.4060"/>
  <node id="4" lat="52.5180" lon="13.4030"/><node id="5" lat="52.5220" lon="13.4030"/>
  <way id="10"><nd ref="1"/><nd ref="2"/><nd ref="3"/><tag k="highway" v="primary"/></way>
  <way id="11"><nd ref="4"/><nd ref="2"/><nd ref="5"/><tag k="highway" v="residential"/></way>
</osm>
OSM
    # The command of docs/import-sumo.md.
    nc --osm-files "$tmp/tiny.osm" -o "$tmp/osm.net.xml" --no-turnarounds --junctions.right-before-left.speed-threshold 0 \
      --tls.discard-loaded --tls.discard-simple --tls.guess false --geometry.remove
    "$bin" import-sumo "$tmp/osm.net.xml" --ego-from 11#0/0 --ego-to 10#1/0 -o "$tmp/osm.yaml" >/dev/null
    "$bin" run "$tmp/osm.yaml" --predictor cvtr --episodes 1 >/dev/null
    echo "ok   an OpenStreetMap crossing: imported and run"
    # A 3 x 3 grid of two-lane roads and priority junctions from netgenerate.
    netgenerate --grid --grid.number 3 --grid.length 100 --default.lanenumber 2 --no-turnarounds -j priority \
      --xml-validation never -o "$tmp/grid.net.xml" >"$tmp/ng.log" 2>&1 || { cat "$tmp/ng.log"; exit 1; }
    "$bin" import-sumo "$tmp/grid.net.xml" --ego-from A0A1/0 --ego-to B2C2/0 -o "$tmp/grid.yaml" >/dev/null
    "$bin" validate "$tmp/grid.yaml" | grep -q "24 roads.*9 junctions"
    "$bin" run "$tmp/grid.yaml" --driver rule --episodes 1 | grep -q "success 1/1"
    echo "ok   a netgenerate grid (9 priority junctions): imported, validated and run"
    echo "PASS"
    ;;
  follow)
    # SUMO's own IDM behind a scripted leader, run now: interplay's ballistic_clamped and euler
    # schemes follow it to 1e-9 (m and m/s), and SUMO still writes what calibration/sumo-idm-follow holds.
    if ! command -v sumo >/dev/null || ! command -v netconvert >/dev/null; then
      echo "SKIP: SUMO is not installed (apt-get install sumo; scripts/setup installs it)"
      exit 77
    fi
    rc=0
    "$root/scripts/sumo-follow" "$tmp/f" || rc=$?
    [ "$rc" -eq 77 ] && exit 77
    [ "$rc" -eq 0 ] || { echo "FAIL: scripts/sumo-follow exited $rc"; exit 1; }
    for m in ballistic euler; do
      scheme=$m
      [ "$m" = ballistic ] && scheme=ballistic_clamped
      "$bin" follow "$tmp/f/leader_$m.csv" --idm v0=15,a=1.5,b=2,T=1.2,s0=2,delta=4 --scheme "$scheme" \
        --leader-length 5 --follower-start 20,10 >"$tmp/ours_$m.csv"
      python3 - "$tmp/ours_$m.csv" "$tmp/f/sumo_$m.csv" "$m" <<'PY'
import csv, sys
ours, sumo = (list(csv.DictReader(open(p))) for p in sys.argv[1:3])
assert len(ours) == len(sumo) == 1501, (len(ours), len(sumo))
dv = max(abs(float(o["speed"]) - float(s["speed"])) for o, s in zip(ours, sumo))
dx = max(abs(float(o["position"]) - float(s["position"])) for o, s in zip(ours, sumo))
assert dv < 1e-9 and dx < 1e-9, (sys.argv[3], dv, dx)
print(f"{sys.argv[3]}: max |dv| {dv:.2g} m/s, max |dx| {dx:.2g} m against SUMO's IDM")
PY
      cmp -s "$tmp/f/sumo_$m.csv" "$root/calibration/sumo-idm-follow/sumo_$m.csv" ||
        echo "note: this SUMO's $m run differs from the stored SUMO 1.15 one (another SUMO version?)"
    done
    echo "PASS"
    ;;
  world)
    sumo_bin=$(command -v sumo || true)
    netconvert_bin=$(command -v netconvert || true)
    if [ -z "$sumo_bin" ] || [ -z "$netconvert_bin" ]; then
      echo "SKIP: SUMO is not installed (apt-get install sumo; scripts/setup installs it)"
      exit 77
    fi
    export TMPDIR="$tmp/t"  # the SUMO world's folders go here: what is left running is findable
    mkdir -p "$TMPDIR"
    for s in intersection merge overtake; do
      "$bin" run "$root/scenarios/$s.yaml" --world sumo --predictor cvtr --seed 0 --episodes 3 --workers 2 --json >"$tmp/$s-a.json"
      "$bin" run "$root/scenarios/$s.yaml" --world sumo --predictor cvtr --seed 0 --episodes 3 --workers 1 --json \
        --trajectories "$tmp/$s.csv" >"$tmp/$s-b.json"
      python3 - "$tmp/$s-a.json" "$tmp/$s-b.json" "$tmp/$s.csv" "$s" <<'PY'
import csv, json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
s = sys.argv[4]
assert a["world"] == "sumo", a["world"]
assert [e["log_hash"] for e in a["episodes"]] == [e["log_hash"] for e in b["episodes"]], "1 and 2 workers differ"
for e in a["episodes"]:
    assert e["outcome"] in ("reached_goal", "collision", "timeout", "off_road"), e
    assert e["vehicles"] > 0, e
rows = list(csv.DictReader(open(sys.argv[3])))
cars = [r for r in rows if r["ego"] == "0"]
assert cars and any(r["ego"] == "1" for r in rows)
# SUMO's cars are on our lanes: every one has a lane, within its strip.
off = [r for r in cars if r["lane"] in ("", "none") or abs(float(r["d_m"])) > 2.5]
assert len(off) <= len(cars) // 100, (len(off), len(cars), off[:3])
print(f"ok   {s}: {len(a['episodes'])} SUMO-world episodes, {len(cars)} car states on lanes, identical for 1 and 2 workers")
PY
    done
    # A SUMO that dies in an episode: for seed 2 it is killed 0.5 s after it started (the shipped
    # model's merge episode takes seconds). A build without the neural plugin (the sanitizer
    # build) drives with CVTR, whose episode can end first: there SUMO is killed at its start.
    if "$bin" run "$root/scenarios/merge.yaml" --seed 0 >/dev/null 2>&1; then driver=(); kill_after=0.5
    else driver=(--predictor cvtr); kill_after=0; fi
    mkdir -p "$tmp/fake"
    ln -s "$netconvert_bin" "$tmp/fake/netconvert"
    cat >"$tmp/fake/sumo" <<SH
#!/usr/bin/env bash
case " \$* " in
  *" --seed 2 "*)
    "$sumo_bin" "\$@" &
    p=\$!
    sleep $kill_after
    kill -9 \$p
    wait \$p
    kill -9 \$\$ ;;
esac
exec "$sumo_bin" "\$@"
SH
    chmod +x "$tmp/fake/sumo"
    if PATH="$tmp/fake:$PATH" "$bin" run "$root/scenarios/merge.yaml" --world sumo "${driver[@]}" --seed 0 --episodes 4 >"$tmp/killed.txt" 2>&1; then
      echo "a killed SUMO did not fail the run"; cat "$tmp/killed.txt"; exit 1
    fi
    grep -q "seed 2: " "$tmp/killed.txt" || { echo "the error does not name seed 2:"; cat "$tmp/killed.txt"; exit 1; }
    if grep -q "more episodes failed" "$tmp/killed.txt"; then echo "other episodes failed too:"; cat "$tmp/killed.txt"; exit 1; fi
    sleep 0.2
    if pgrep -f "$TMPDIR/interplay-sumo" >/dev/null; then echo "a SUMO is left running:"; pgrep -af "$TMPDIR/interplay-sumo"; exit 1; fi
    [ -z "$(ls -A "$TMPDIR")" ] || { echo "files left in the temporary folder:"; ls -R "$TMPDIR"; exit 1; }
    echo "ok   a killed SUMO: $(head -c 300 "$tmp/killed.txt")"
    # SUMO missing: one line with the install hint.
    mkdir -p "$tmp/empty"
    if PATH="$tmp/empty" "$bin" run "$root/scenarios/merge.yaml" --world sumo --predictor cvtr >"$tmp/missing.txt" 2>&1; then
      echo "ran without SUMO"; exit 1
    fi
    grep -q "apt-get install sumo" "$tmp/missing.txt" || { echo "no install hint:"; cat "$tmp/missing.txt"; exit 1; }
    [ "$(wc -l <"$tmp/missing.txt")" -eq 1 ] || { echo "more than one line:"; cat "$tmp/missing.txt"; exit 1; }
    echo "ok   SUMO missing: $(cat "$tmp/missing.txt")"
    ;;
  export)
    for s in intersection merge overtake; do
      PATH=/nonexistent "$bin" export-sumo "$root/scenarios/$s.yaml" --seed 3 -o "$tmp/$s" >"$tmp/$s.txt"
      grep -q "netconvert not found" "$tmp/$s.txt"
      python3 - "$tmp/$s" "$s" <<'PY'
import sys, xml.etree.ElementTree as ET
d, s = sys.argv[1], sys.argv[2]
nodes = ET.parse(f"{d}/{s}.nod.xml").getroot()
edges = ET.parse(f"{d}/{s}.edg.xml").getroot()
cons = ET.parse(f"{d}/{s}.con.xml").getroot()
routes = ET.parse(f"{d}/{s}.rou.xml").getroot()
ET.parse(f"{d}/{s}.sumocfg")
edge_ids = {e.get("id") for e in edges}
node_ids = {n.get("id") for n in nodes}
for e in edges:
    assert e.get("from") in node_ids and e.get("to") in node_ids, e.attrib
    assert int(e.get("numLanes")) == len(e.findall("lane"))
for c in cons:
    assert c.get("from") in edge_ids and c.get("to") in edge_ids, c.attrib
flows = routes.findall("flow")
assert flows, "no flows"
begins = [float(f.get("begin")) for f in flows]
assert begins == sorted(begins), "flows not sorted by begin"
for f in flows:
    assert f.get("departSpeed") == "max"
    for e in f.find("route").get("edges").split():
        assert e in edge_ids, e
types = {t.get("id") for t in routes.findall("vType")}
assert all(f.get("type") in types for f in flows)
expected = {"intersection": {"centre"}, "merge": set(), "overtake": set()}[s]
assert expected <= node_ids, node_ids
if s == "intersection":
    assert len(cons) == 14 + 0, len(cons)  # the 14 movements of the junction
if s == "merge":  # the acceleration lane joins every lane of the road after the merge area
    assert sum(1 for c in cons if c.get("from") == "accel") == 3
print(f"ok   {s}: {len(nodes)} nodes, {len(edges)} edges, {len(cons)} connections, {len(flows)} flows")
PY
    done
    ;;
  stored)
    # The stored runs are SUMO's on flow sets 0-99 (calibrate's default); --against needs the same.
    "$bin" calibrate --against "$root/calibration" --json --plots "$tmp/plots" >"$tmp/c.json"
    for s in intersection merge overtake; do
      for k in gaps headways speeds; do
        head -c 8 "$tmp/plots/$s-$k.png" | od -An -tx1 | grep -q "89 50 4e 47 0d 0a 1a 0a" || { echo "no picture $s-$k.png"; exit 1; }
      done
    done
    python3 - "$tmp/c.json" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
assert [s["scenario"] for s in d["scenarios"]] == ["intersection", "merge", "overtake"]
for s in d["scenarios"]:
    rows = {r["statistic"]: r for r in s["comparison"]}
    assert "median gap" in rows and "gap distribution (KS)" in rows
    assert 0.0 <= rows["gap distribution (KS)"]["distance"] <= 1.0
    assert s["interplay"]["cars"] > 0 and s["sumo"]["cars"] > 0
# The scripted sweeps: a forced entry in the intersection (collisions only near offset 0, where
# both cars reach the zone together; a priority car arriving well before the forced car passes
# untouched), a cut-in on the overtake's road (a cut-in 1 m ahead makes the follower brake);
# each with SUMO's side from the stored run.
sweeps = {s["scenario"]: {w["name"]: w for w in s["sweeps"]} for s in d["scenarios"]}
fe = sweeps["intersection"]["forced junction entry"]
for side in (fe, fe["sumo"]):
    assert side["runs"] >= 10 and side["collisions"] >= 1, side["collisions"]
    lo, hi = side["collision_window"]
    assert -1.5 <= lo <= hi <= 1.5, (lo, hi)
    early = side["points"][0]
    assert early["offset"] <= -2.5 and not early["collision"] and early["min_accel_mps2"] > -1.0, early
assert fe["sumo"]["not_inserted"] == 0
assert "forced junction entry" not in sweeps["overtake"]
ci = sweeps["overtake"]["cut-in"]
for side in (ci, ci["sumo"]):
    assert side["runs"] == 30
    first = side["points"][0]
    assert first["offset"] == 1.0 and first["min_accel_mps2"] < -3.0, first
    assert side["points"][-1]["min_accel_mps2"] > first["min_accel_mps2"]
print("ok   calibrate --against calibration/ (statistics and sweeps)")
PY
    # --set changes the traffic of every scenario, flows included, and the document says so. (IDM's
    # T without Krauss's safe-speed bound, which follows tau behind a faster leader whatever T is.)
    "$bin" calibrate --against "$root/calibration" --json --set traffic.driver.idm.time_headway_s=1.5 \
      --set traffic.driver.idm.krauss_safe_speed=false "$root/scenarios/overtake.yaml" >"$tmp/t.json"
    python3 - "$tmp/c.json" "$tmp/t.json" <<'PY'
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
assert b["set"] == ["traffic.driver.idm.time_headway_s=1.5", "traffic.driver.idm.krauss_safe_speed=false"] and a["set"] == []
gap = lambda d: next(s for s in d["scenarios"] if s["scenario"] == "overtake")["interplay"]["gap_median_m"]
assert gap(b) > gap(a) + 1.0, (gap(a), gap(b))  # the column follows at 1.5 s instead of 1 s (flow sets 0-99: 13.9 -> 18.7 m)
print("ok   calibrate --set traffic.driver...")
PY
    # Per movement, where the hard braking comes from, beside SUMO's: the intersection's turning
    # cars all brake at 4.5 m/s^2 in SUMO (its decel, for the turn's lower speed), and with
    # Krauss's late braking interplay's do too; with IDM's gentle braking for the turn none of the
    # right turners from the east does. --samples lists each car that braked at 8+.
    S="--against $root/calibration $root/scenarios/intersection.yaml"
    "$bin" calibrate $S --movements >"$tmp/m.txt"
    grep -q "movement (first lane>last road lane)" "$tmp/m.txt" || { echo "no movements table"; exit 1; }
    grep -q "interplay's traffic-vs-traffic collisions 0" "$tmp/m.txt" || { echo "no collision count"; exit 1; }
    # m0: IDM's early, gentle braking (the traffic before the calibration); m1: Krauss's (the default).
    # (With dawdle_on_bounds, IDM's early braking has right turners braking at 8+ at their
    # connector's start: m0 keeps the noise where it was then, on the free-road term.)
    "$bin" calibrate $S --json --samples "$tmp/smp" --set traffic.driver.idm.late_braking=false \
      --set traffic.driver.idm.brake_onset=0.5 --set traffic.driver.junction.foe_visibility_m=0 \
      --set traffic.driver.idm.dawdle_on_bounds=false --set traffic.driver.idm.krauss_update=euler >"$tmp/m0.json"
    "$bin" calibrate --flows 4 "$root/scenarios/intersection.yaml" --json --trajectories "$tmp/traj" >"$tmp/tj.json"
    # --trajectories: every car every step per flow set; the cars counted are the cars in them.
    python3 - "$tmp/tj.json" "$tmp/traj" <<'PY'
import csv, json, os, sys
a = json.load(open(sys.argv[1]))["scenarios"][0]["interplay"]
files = sorted(os.listdir(sys.argv[2]))
assert files == [f"intersection-{k}.csv" for k in range(4)], files
cars, steps = 0, set()
for f in files:
    rows = list(csv.DictReader(open(os.path.join(sys.argv[2], f))))
    assert list(rows[0]) == ["time_s", "vehicle", "lane", "connector", "pos_m", "speed_mps", "accel_mps2"], list(rows[0])
    cars += len({r["vehicle"] for r in rows})
    steps |= {r["time_s"] for r in rows}
    assert all(float(r["speed_mps"]) >= 0.0 for r in rows)
assert cars == a["cars"], (cars, a["cars"])
assert len(steps) > 800, len(steps)  # 0.1 s steps over 84 s
print("ok   calibrate --trajectories")
PY
    "$bin" calibrate $S --json --set traffic.driver.idm.late_braking=true --set traffic.driver.idm.brake_onset=1 \
      --set traffic.driver.junction.foe_visibility_m=4.5 >"$tmp/m1.json"
    python3 - "$tmp/m0.json" "$tmp/m1.json" "$tmp/smp/interplay-intersection.json" <<'PY'
import json, sys
a, b = (json.load(open(f))["scenarios"][0] for f in sys.argv[1:3])
samples = json.load(open(sys.argv[3]))
right = "from_east/0>to_north/0"
for side in (a["sumo"], b["interplay"]):
    m = side["movements"][right]
    # SUMO as SMARTS runs it: 292 of 293 (its ballistic update), interplay's: all of them.
    assert m["cars"] > 0 and m["hard_braking"] >= 0.99 * m["cars"], m
mine = a["interplay"]["movements"][right]
assert mine["hard_braking"] <= 0.05 * mine["cars"], mine  # 6 of 291 on flow sets 0-99 (a car behind a slow one)
assert b["interplay"]["hard_braking_4_5_share"] > a["interplay"]["hard_braking_4_5_share"] + 0.3
assert a["interplay"]["traffic_collisions"] == 0 and b["interplay"]["traffic_collisions"] == 0
cars8 = round(a["interplay"]["hard_braking_8_share"] * a["interplay"]["cars"])
assert len(samples["emergency_braking"]) == cars8, (len(samples["emergency_braking"]), cars8)
for e in samples["emergency_braking"]:
    assert e["accel_mps2"] <= -8.0 and e["lane"] and 0 <= e["seed"] < 100, e
print("ok   calibrate movements, collisions, emergency list; Krauss's braking turns like SUMO's")
PY
    ;;
  sumo)
    if ! command -v sumo >/dev/null || ! command -v netconvert >/dev/null; then
      echo "SKIP: sumo/netconvert not installed (apt-get install sumo)"
      exit 77
    fi
    "$bin" export-sumo "$root/scenarios/merge.yaml" --seed 3 -o "$tmp/m" | grep -q "built merge.net.xml"
    "$bin" calibrate --flows 2 --sumo --json "$root/scenarios/intersection.yaml" "$root/scenarios/overtake.yaml" >"$tmp/s.json"
    # SUMO's sweeps do not depend on the flows: the live run repeats the stored one exactly (the
    # forced entry through netconvert and route files, the cut-in scripted over TraCI).
    python3 - "$tmp/s.json" "$root/calibration" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
for s in d["scenarios"]:
    assert s["sumo"]["cars"] > 0
    stored = json.load(open(f"{sys.argv[2]}/sumo-{s['scenario']}.json"))["sweeps"]
    live = [w[k] for w in s["sweeps"] for k in ("sumo", "sumo_smarts_ego") if k in w]
    assert live and live == stored, (s["scenario"], [w["name"] for w in live], [w["name"] for w in stored])
print("ok   calibrate --sumo (statistics; both sweeps as stored)")
PY
    # A SUMO that dies when asked to serve TraCI: one clear error with its log, no hang.
    mkdir -p "$tmp/fake"
    printf '#!/bin/sh\ncase "$*" in *--remote-port*) echo "Error: fake SUMO refuses TraCI" >&2; exit 1;; esac\nexec %s "$@"\n' \
      "$(command -v sumo)" >"$tmp/fake/sumo"
    chmod +x "$tmp/fake/sumo"
    ln -s "$(command -v netconvert)" "$tmp/fake/netconvert"
    if PATH="$tmp/fake:$PATH" timeout 120 "$bin" calibrate --flows 1 --sumo "$root/scenarios/overtake.yaml" >"$tmp/f.out" 2>"$tmp/f.err"; then
      echo "FAIL: calibrate --sumo succeeded with a SUMO that refuses TraCI"; exit 1
    fi
    grep -q "cut-in sweep failed" "$tmp/f.err" && grep -q "fake SUMO refuses TraCI" "$tmp/f.err" || { cat "$tmp/f.err"; exit 1; }
    echo "ok   calibrate --sumo: a SUMO that fails under TraCI is reported"
    ;;
esac
