// The one configuration system: a struct lists its keys once; loading (all errors at once),
// assignments, dumps and the reference table all come from that list.

#include <doctest/doctest.h>

#include <fstream>
#include <string>

#include "interplay/sim/config.hpp"
#include "interplay/sim/episode.hpp"
#include "interplay/sim/params.hpp"

using namespace interplay::sim;

namespace {

struct Inner {
  double gap_m = 2.5;
  std::vector<double> steps{1.0, 2.0};
  template <class V>
  void visit(V& v) {
    v.field("gap_m", gap_m, 0.0, 10.0, "m", "a gap");
    v.list("steps", steps, -5.0, 5.0, "s", "some steps");
  }
};

struct Outer {
  enum class Mode { kA, kB };
  int count = 3;
  bool on = true;
  std::uint64_t seed = 7;
  Mode mode = Mode::kA;
  Distribution speed = Distribution::uniform(1.0, 2.0);
  std::vector<std::string> files{"a.yaml"};
  Inner inner;
  template <class V>
  void visit(V& v) {
    v.field("count", count, 1, 10, "", "how many");
    v.field("on", on, "switch");
    v.field("seed", seed, 0.0, 1e15, "the seed");
    v.choice("mode", mode, {{"a", Mode::kA}, {"b", Mode::kB}}, "a mode");
    v.field("speed", speed, 0.0, 5.0, "m/s", "a drawn speed");
    v.list("files", files, "inputs");
    v.section("inner", inner, "nested");
  }
};

}  // namespace

TEST_CASE("config: every key of a struct, its defaults dumped and read back exactly") {
  Outer a;
  a.count = 9;
  a.mode = Outer::Mode::kB;
  a.inner.gap_m = 0.1 + 0.2;  // not a short decimal: the dump must still read back to the same double
  a.speed = Distribution::normal(2.0, 0.5, 1.0, 3.0);
  const Schema s = describe(a);
  CHECK(s.params.size() == 8);
  CHECK(s.find("inner.gap_m") != nullptr);
  Outer b, c;
  load_yaml_text(describe(b), dump_yaml(s, true), "dump.yaml");
  from_json_text(describe(c), to_json_text(s), "dump.json");
  for (Outer* x : {&b, &c}) {
    CHECK(x->count == 9);
    CHECK(x->mode == Outer::Mode::kB);
    CHECK(x->inner.gap_m == a.inner.gap_m);
    CHECK(x->speed.kind == Distribution::Kind::kNormal);
    CHECK(x->speed.max == 3.0);
    CHECK(x->files == a.files);
  }
  CHECK(dump_yaml(describe(b), false) == dump_yaml(s, false));
  const std::string md = markdown_table(s);
  CHECK(md.find("| `inner.gap_m` | `0.30000000000000004` | [0, 10] | m | a gap |") != std::string::npos);
}

TEST_CASE("config: a file's problems are reported all at once, each with file, line and key") {
  Outer o;
  const std::string text = "count: 0\nmode: c\ninner:\n  gap_m: x\n  bogus: 1\nseed: -1\nfiles: []\non: true\non: false\n";
  try {
    load_yaml_text(describe(o), text, "bad.yaml");
    FAIL("no error");
  } catch (const ConfigError& e) {
    const std::string w = e.what();
    CHECK(w.find("bad.yaml:1: count: expected an integer in [1, 10], got 0") != std::string::npos);
    CHECK(w.find("bad.yaml:2: mode: expected one of a, b, got \"c\"") != std::string::npos);
    CHECK(w.find("bad.yaml:4: inner.gap_m: expected a number in [0, 10], got \"x\"") != std::string::npos);
    CHECK(w.find("bad.yaml:5: inner.bogus: unknown key: expected one of gap_m, steps") != std::string::npos);
    CHECK(w.find("bad.yaml:6: seed: expected an integer") != std::string::npos);
    CHECK(w.find("bad.yaml:7: files: expected at least one value") != std::string::npos);
    CHECK(w.find("bad.yaml:9: on: duplicate key") != std::string::npos);
  }
  CHECK(o.count == 3);  // keys with errors keep their values
}

TEST_CASE("config: --set assignments are checked like file values") {
  Outer o;
  const Schema s = describe(o);
  apply_assignment(s, "inner.steps=[0.5, -1]");
  apply_assignment(s, "speed={uniform: [0, 4]}");
  apply_assignment(s, "mode=b");
  CHECK(o.inner.steps == std::vector<double>{0.5, -1.0});
  CHECK(o.speed.b == 4.0);
  CHECK(o.mode == Outer::Mode::kB);
  CHECK_THROWS_WITH(apply_assignment(s, "inner.gap_m=11"), doctest::Contains("--set: inner.gap_m: expected a number in [0, 10], got 11"));
  CHECK_THROWS_WITH(apply_assignment(s, "inner=3"), doctest::Contains("inner: is a section"));
  CHECK_THROWS_WITH(apply_assignment(s, "gap=3"), doctest::Contains("did you mean inner.gap_m"));
  CHECK_THROWS_WITH(apply_assignment(s, "count"), doctest::Contains("expected KEY.PATH=VALUE"));
}

TEST_CASE("config: the simulator's parameter structs have a doc for every key") {
  DriverParams d;
  EpisodeParams e;
  SimulationParams sim;
  VehicleParams v;
  for (const Schema& s : {describe(d), describe(e), describe(sim), describe(v)})
    for (const ParamInfo& p : s.params) {
      CAPTURE(p.path);
      CHECK_FALSE(p.doc.empty());
    }
}
