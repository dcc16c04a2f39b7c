#include <doctest/doctest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "interplay/predictor/neural.hpp"

namespace fs = std::filesystem;
using namespace interplay;

namespace {

const fs::path kShared = fs::path(INTERPLAY_SHARED_DIR) / "reference";
constexpr double kParity = 1e-4;

// A scene with `present` real neighbours (slots beyond are padding), every value non-zero.
sim::Observation scene(int present, float salt = 0.0f) {
  sim::Observation o;
  for (int t = 0; t < 11; ++t) {
    o.ego(t, 0) = -1.0f * (10 - t) + 1e-3f;
    o.ego(t, 3) = 10.0f;
    for (int i = 0; i < present; ++i) {
      o.neighbor(i, t, 0) = 5.0f + 4.0f * i - 0.9f * (10 - t) + salt;
      o.neighbor(i, t, 1) = 3.2f * (i % 2);
      o.neighbor(i, t, 3) = 9.0f;
    }
  }
  for (int k = 0; k < 3; ++k)
    for (int w = 0; w < 51; ++w) {
      float* e = o.ego_map.data() + (k * 51 + w) * 4;
      e[0] = static_cast<float>(w);
      e[1] = 3.2f * k;
      e[3] = 13.89f;
      for (int i = 0; i < present; ++i) {
        float* m = o.neighbors_map.data() + ((i * 3 + k) * 51 + w) * 4;
        m[0] = 5.0f + 4.0f * i + w;
        m[1] = 3.2f * k;
        m[3] = 13.89f;
      }
    }
  return o;
}

sim::PlanBatch plans(int k, float speed) {
  sim::PlanBatch p;
  p.count = k;
  p.data.assign(static_cast<std::size_t>(k) * 30 * 5, 0.0f);
  for (int c = 0; c < k; ++c)
    for (int t = 0; t < 30; ++t) {
      float* q = p.plan(c) + t * 5;
      q[0] = (speed + c) * 0.1f * (t + 1);
      q[1] = 0.05f * c * t;
      q[3] = speed + c;
    }
  return p;
}

double max_diff(const sim::Prediction& a, int ka, const sim::Prediction& b, int kb, int agent) {
  double m = 0.0;
  for (int i = 0; i < 90; ++i) m = std::max(m, static_cast<double>(std::abs(a.at(ka, agent)[i] - b.at(kb, agent)[i])));
  return m;
}

}  // namespace

TEST_CASE("parity with the reference test vectors (skipped without ../shared/reference)") {
  if (!fs::exists(kShared / "weights.json")) {
    MESSAGE("SKIPPED: " << kShared << " not found");
    return;
  }
  struct Case {
    fs::path weights, dir;
  };
  const std::vector<Case> cases{{kShared / "weights.json", kShared / "cases" / "b1"},
                                {kShared / "weights.json", kShared / "cases" / "b4"},
                                {kShared / "nointeraction" / "weights.json", kShared / "nointeraction" / "cases" / "n4"}};
  for (const Case& c : cases) {
    const predictor::ParityReport r = predictor::check_parity(c.weights, c.dir);
    CAPTURE(c.dir.string());
    CHECK(r.ok());
    CHECK(r.tensors.size() == 9);  // prediction, 7 intermediates, the planning path
    for (const auto& t : r.tensors) {
      CAPTURE(t.name);
      CHECK(t.max_abs_error <= kParity);
    }
  }
}

TEST_CASE("shapes and validity: K candidates x 5 slots x 30 steps x 3; absent slots flagged") {
  auto m = predictor::NeuralPredictor::create(true, 3);
  const auto p = m->predict(scene(3), plans(7, 8.0f));
  CHECK(p.candidates == 7);
  CHECK_FALSE(p.shared);
  CHECK(p.data.size() == 7u * 5 * 30 * 3);
  CHECK(p.valid[0]);
  CHECK(p.valid[2]);
  CHECK_FALSE(p.valid[3]);
  for (float v : p.data) CHECK(std::isfinite(v));
}

TEST_CASE("masking: a padded slot's garbage does not change the other agents' predictions") {
  auto m = predictor::NeuralPredictor::create(true, 4);
  const sim::Observation clean = scene(2);
  sim::Observation dirty = clean;
  // Slot 3 is padding (current x == 0) but carries garbage everywhere else, in its map too.
  for (int t = 0; t < 11; ++t)
    for (int f = 1; f < 5; ++f) dirty.neighbor(3, t, f) = 37.0f * f + t;
  for (int t = 0; t < 10; ++t) dirty.neighbor(3, t, 0) = 11.0f;
  for (int k = 0; k < 3 * 51 * 4; ++k) dirty.neighbors_map[static_cast<std::size_t>(3 * 3 * 51 * 4 + k)] = 0.5f;
  const auto a = m->predict(clean, plans(3, 9.0f));
  const auto b = m->predict(dirty, plans(3, 9.0f));
  CHECK_FALSE(b.valid[3]);
  for (int k = 0; k < 3; ++k)
    for (int i = 0; i < 2; ++i) CHECK(max_diff(a, k, b, k, i) < 1e-6);
}

TEST_CASE("interaction: the plan changes the predictions only when use_interaction is on") {
  const sim::Observation o = scene(3);
  auto with = predictor::NeuralPredictor::create(true, 5);
  const auto p = with->predict(o, plans(2, 6.0f));
  // Two candidates (different plans) give different futures for every present agent.
  for (int i = 0; i < 3; ++i) CHECK(max_diff(p, 0, p, 1, i) > 1e-4);
  auto without = predictor::NeuralPredictor::create(false, 5);
  CHECK_FALSE(without->use_interaction());
  const auto q1 = without->predict(o, plans(2, 6.0f));
  const auto q2 = without->predict(o, plans(2, 12.0f));
  CHECK(q1.shared);
  for (int i = 0; i < 3; ++i) {
    CHECK(max_diff(q1, 0, q1, 1, i) == 0.0);
    CHECK(max_diff(q1, 0, q2, 0, i) == 0.0);
  }
}

TEST_CASE("checkpoints: save/load round trip; truncated, corrupt and foreign files are clear errors") {
  const fs::path dir = fs::temp_directory_path() / "interplay_test_neural";
  fs::create_directories(dir);
  auto m = predictor::NeuralPredictor::create(true, 9);
  const fs::path file = dir / "model.ipred";
  m->save(file);
  auto back = predictor::NeuralPredictor::load(file);
  CHECK(back->use_interaction());
  const auto a = m->predict(scene(4), plans(4, 7.0f));
  const auto b = back->predict(scene(4), plans(4, 7.0f));
  CHECK(a.data == b.data);  // bit-identical
  const std::string bytes = [&] {
    std::ifstream in(file, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  auto write = [&](const char* name, const std::string& content) {
    std::ofstream(dir / name, std::ios::binary) << content;
    return dir / name;
  };
  CHECK_THROWS_WITH(predictor::NeuralPredictor::load(write("trunc.ipred", bytes.substr(0, bytes.size() - 100))),
                    doctest::Contains("truncated"));
  std::string flipped = bytes;
  flipped[flipped.size() - 7] ^= 0x5a;
  CHECK_THROWS_WITH(predictor::NeuralPredictor::load(write("flip.ipred", flipped)), doctest::Contains("checksum mismatch"));
  CHECK_THROWS_WITH(predictor::NeuralPredictor::load(write("junk.ipred", "hello world, not a model")), doctest::Contains("bad magic"));
  CHECK_THROWS_WITH(predictor::NeuralPredictor::load(dir / "none.ipred"), doctest::Contains("cannot open"));
  std::string version = bytes;
  version[8] = 9;
  CHECK_THROWS_WITH(predictor::NeuralPredictor::load(write("ver.ipred", version)), doctest::Contains("format version 9"));
  // Reference weights of the wrong variant for a case, or a missing .bin, are named errors too.
  if (fs::exists(kShared / "weights.json")) {
    // The interaction weights on the no-interaction case: a failed report, not a crash.
    CHECK_FALSE(predictor::check_parity(kShared / "weights.json", kShared / "nointeraction" / "cases" / "n4").ok());
    fs::copy_file(kShared / "weights.json", dir / "weights.json", fs::copy_options::overwrite_existing);
    CHECK_THROWS_WITH(predictor::NeuralPredictor::from_reference(dir / "weights.json"), doctest::Contains("cannot open"));
  }
}
