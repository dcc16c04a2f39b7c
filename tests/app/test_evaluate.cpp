#include <doctest/doctest.h>

#include <map>

#include "eval/bench.hpp"
#include "core/episodes.hpp"
#include "eval/evaluate.hpp"

using namespace interplay;
using namespace interplay::app;

TEST_CASE("evaluate: the same numbers for 1 and 2 workers; the oracle's row is exact; failures are the bench's") {
  EvaluateConfig c;
  c.scenario_files = {INTERPLAY_SOURCE_DIR "/scenarios/intersection.yaml"};
  c.drivers = {"cvtr"};
  c.predictors = {"cvtr"};
  c.seeds = {0, 1, 2, 3, 4, 5};
  c.workers = 1;
  const EvaluateResult one = run_evaluate(c);
  c.workers = 2;
  const EvaluateResult two = run_evaluate(c);
  CHECK(to_json(one).dump() == to_json(two).dump());
  REQUIRE(one.drivers.size() == 1);
  const ScenarioEval& s = one.drivers[0].scenarios.at(0);
  CHECK(s.episodes == 6);
  CHECK(s.cycles > 50);
  REQUIRE(s.predictors.size() == 2);
  const PredictorEval& oracle = s.predictors[0];
  CHECK(oracle.method == "oracle");
  for (const FutureStats* f : {&oracle.interacting, &oracle.independent}) {
    CHECK(f->ade_executed.n > 0);
    CHECK(f->ade_executed.value() == 0.0);
    CHECK(f->ade_other.value() == 0.0);
    CHECK(f->reaction_error.value() == 0.0);
  }
  CHECK(oracle.cost.collision_error.value() == 0.0);
  CHECK(oracle.cost.choice_changed == 0);
  // Some agents react to the ego's plan, and CVTR, which ignores the plan, misses exactly that.
  const PredictorEval& cvtr = s.predictors[1];
  CHECK(cvtr.interacting.true_change.value() > 0.0);
  CHECK(cvtr.interacting.predicted_change.value() == 0.0);
  CHECK(cvtr.interacting.reaction_error.value() == doctest::Approx(cvtr.interacting.true_change.value()));
  CHECK(oracle.independent.true_change.value() < c.interacting_m);  // by the definition of the classes
  CHECK(cvtr.cost.cycles == s.evaluated_cycles);
  // The episodes are the bench's: the same seeds fail.
  DriverSpec d;
  d.predictor = "cvtr";
  auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(c.scenario_files[0]));
  const auto bench = run_episodes(sc, c.seeds, 1, {}, d);
  std::vector<std::uint64_t> failed, attributed;
  for (const auto& e : bench)
    if (e.outcome != sim::EpisodeEvent::kReachedGoal) failed.push_back(e.seed);
  for (const FailureCause& f : s.failures) attributed.push_back(f.seed);
  CHECK(failed == attributed);
  CHECK(s.reached_goal == static_cast<long>(c.seeds.size() - failed.size()));
}

TEST_CASE("failure attribution: the last cycle with a contact-free candidate decides") {
  const auto at = [](double t, bool chosen_collides, bool predicted_safe, bool any_safe, bool truth_collides) {
    CycleRecord r;
    r.time_s = t;
    r.chosen_collides = chosen_collides;
    r.chosen_predicted_safe = predicted_safe;
    r.any_safe = any_safe;
    r.truth_choice_collides = truth_collides;
    return r;
  };
  const auto cause = [](const std::vector<CycleRecord>& r) { return attribute_failure(r, sim::EpisodeEvent::kCollision, 10.0, 3.0).cause; };
  // Nothing was safe in the last 3 s (a safe cycle before that does not count).
  CHECK(cause({at(6.0, false, true, true, false), at(7.5, true, true, false, true), at(9.5, true, false, false, true)}) == "no_safe_candidate");
  CHECK(cause({at(7.5, true, true, true, false), at(9.5, true, false, false, true)}) == "prediction_miss");
  CHECK(cause({at(7.5, true, false, true, false), at(9.5, true, false, false, true)}) == "prediction_alarm");
  CHECK(cause({at(7.5, true, true, true, true)}) == "cost");
  CHECK(cause({at(7.5, false, true, true, false), at(9.0, true, true, false, true)}) == "beyond_cycle");
  const FailureCause f = attribute_failure({at(8.0, true, true, true, false)}, sim::EpisodeEvent::kCollision, 10.0, 3.0);
  CHECK(f.at_s == 8.0);
  CHECK(attribute_failure({}, sim::EpisodeEvent::kTimeout, 80.0, 3.0).cause == "timeout");
  CHECK(attribute_failure({}, sim::EpisodeEvent::kOffRoad, 8.0, 3.0).cause == "off_road");
}
