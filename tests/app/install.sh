#!/usr/bin/env bash
# An installed copy works on its own: `cmake --install` into a temporary prefix, the prefix moved
# elsewhere (the binary finds its data and libinterplay_neural.so relative to itself), `run` with
# the default (neural) model and `bench` from an unrelated folder, and a consumer project that
# builds against the CMake package (find_package(interplay), interplay::sim and interplay::planner).
set -eu
build="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
step() { echo "== $*"; }

step "cmake --install $build --prefix $tmp/prefix"
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log"
mv "$tmp/prefix" "$tmp/moved"  # relocatable: nothing may point back into the prefix or the sources
p="$tmp/moved"
for f in bin/interplay lib/interplay/libinterplay_neural.so share/interplay/scenarios/merge.yaml \
         share/interplay/configs/train.yaml share/interplay/models/interplay.ipred \
         lib/cmake/interplay/interplayConfig.cmake lib/libinterplay_sim.a include/interplay/planner/planner.hpp; do
  [ -e "$p/$f" ] || { echo "FAIL: $f not installed"; exit 1; }
done
if [ -L "$p/share/interplay/scenarios" ]; then echo "FAIL: share/interplay/scenarios is a link"; exit 1; fi

mkdir "$tmp/elsewhere"
cd "$tmp/elsewhere"
step "run (default model) from another folder"
"$p/bin/interplay" run scenarios/merge.yaml --seed 3 -o out-run --render out-run/merge.png | tee run.txt
grep -q "neural (interplay.ipred)" run.txt || { echo "FAIL: run did not use the shipped model"; exit 1; }
[ -s out-run/run.json ] && [ -s out-run/config.yaml ] || { echo "FAIL: run -o wrote no run.json/config.yaml"; exit 1; }
[ -s out-run/merge.png ] || { echo "FAIL: run wrote no picture"; exit 1; }
step "bench (CVTR and the shipped model), 2 seeds"
"$p/bin/interplay" bench --seeds 0-1 --predictor cvtr --predictor neural -o out-bench --json >bench.json
python3 - bench.json <<'PY'
import json, sys
j = json.load(open(sys.argv[1]))
assert len(j["config"]["methods"]) == 2, j["config"]["methods"]
assert len(j["episodes"]) == 3 * 2 * 2, len(j["episodes"])
print("bench:", j["config"]["methods"], len(j["episodes"]), "episodes")
PY
step "INTERPLAY_DATA points at another data folder"
mkdir -p data/scenarios && cp "$p/share/interplay/scenarios/merge.yaml" data/scenarios/only.yaml
INTERPLAY_DATA="$PWD/data" "$p/bin/interplay" validate scenarios/only.yaml >/dev/null

step "consumer project: find_package(interplay)"
mkdir -p consumer
cat >consumer/CMakeLists.txt <<'CM'
cmake_minimum_required(VERSION 3.22)
project(consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 20)
find_package(interplay 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE interplay::planner interplay::sim)
CM
cat >consumer/main.cpp <<'CPP'
#include <cstdio>
#include <memory>

#include "interplay/planner/closed_loop.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/episode.hpp"
#include "interplay/sim/scenario.hpp"

int main(int argc, char** argv) {
  using namespace interplay;
  if (argc < 2) return 2;
  auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(argv[1]));
  sim::Episode ep(sc, {});
  ep.reset(3);
  while (!ep.done()) ep.step(sim::rule_based_plan(ep.world()));
  std::printf("%s: %s after %ld steps\n", sc->name.c_str(), sim::to_string(ep.log().outcome), ep.log().ego_steps);
  return 0;
}
CPP
cmake -S consumer -B consumer/build -DCMAKE_PREFIX_PATH="$p" -DCMAKE_BUILD_TYPE=Release >"$tmp/consumer.log" 2>&1 \
  || { cat "$tmp/consumer.log"; echo "FAIL: consumer configure"; exit 1; }
cmake --build consumer/build >>"$tmp/consumer.log" 2>&1 || { cat "$tmp/consumer.log"; echo "FAIL: consumer build"; exit 1; }
consumer/build/consumer "$p/share/interplay/scenarios/merge.yaml"
echo "install test passed"
