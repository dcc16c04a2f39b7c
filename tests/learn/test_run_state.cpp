// Checkpoint state files on hostile input (no LibTorch: this suite also runs in the sanitizer build).
#include <doctest/doctest.h>

#include <string>

#include "interplay/learn/run_state.hpp"
#include "interplay/sim/config_error.hpp"

using namespace interplay;

namespace {
std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE_MESSAGE(at != std::string::npos, from);
  return text.replace(at, from.size(), to);
}
}  // namespace

TEST_CASE("train state: round trip; every field checked with the file and the field named") {
  learn::TrainState s;
  s.config.episodes = 10;
  s.next_episode = 4;
  s.sample_rng = {1, 2, 3, 4};
  s.recent = {1, 0, 1};
  s.buffer_records = 4;
  s.bytes = {{"predictor_log.csv", 10}, {"planner_log.csv", 20}, {"buffer.bin", 30}};
  const std::string text = learn::train_state_text(s);
  const learn::TrainState back = learn::parse_train_state(text, "state.json");
  CHECK(back.next_episode == 4);
  CHECK(back.sample_rng == s.sample_rng);
  CHECK(back.recent == s.recent);
  CHECK(back.bytes == s.bytes);
  CHECK(back.config.episodes == 10);
  CHECK_THROWS_WITH(learn::parse_train_state(replaced(text, "\"next_episode\": 4", "\"next_episode\": 11"), "state.json"),
                    doctest::Contains("state.json: next_episode: expected an integer in [0, 10], got 11"));
  CHECK_THROWS_WITH(learn::parse_train_state(replaced(text, "\"next_episode\": 4", "\"next_episode\": \"4\""), "state.json"),
                    doctest::Contains("state.json: next_episode: expected an integer in [0, 10], got \"4\""));
  CHECK_THROWS_WITH(learn::parse_train_state(replaced(text, "\"buffer_records\": 4", "\"buffer_records\": 5"), "state.json"),
                    doctest::Contains("buffer_records: expected an integer in [0, 4], got 5"));
  CHECK_THROWS_WITH(learn::parse_train_state(replaced(text, "\"buffer.bin\": 30", "\"buffer.bin\": -30"), "state.json"),
                    doctest::Contains("state.json: bytes.buffer.bin: expected an integer in [0, 9007199254740992], got -30"));
  CHECK_THROWS_WITH(learn::parse_train_state(replaced(text, "\"format\"", "\"recent\": [], \"format\""), "state.json"),
                    doctest::Contains("state.json: duplicate key \"recent\""));
  CHECK_THROWS_AS(learn::parse_train_state(replaced(text, "\"decay_every_steps\": 5000", "\"decay_every_steps\": 0"), "state.json"),
                  sim::ConfigError);
  CHECK_THROWS_WITH(learn::parse_train_state("[]", "state.json"), doctest::Contains("state.json: expected a JSON object"));
  // The fuzzer's finding (fuzz/corpus/state/finding-float-rng-word.json): a float where an integer
  // belongs was converted by nlohmann's get<> with undefined behaviour.
  const std::string words = text.substr(text.find("\"sample_rng\""), text.find("]", text.find("\"sample_rng\"")) - text.find("\"sample_rng\"") + 1);
  CHECK_THROWS_WITH(learn::parse_train_state(replaced(text, words, "\"sample_rng\": [1.40516e+20, 2, 3, 4]"), "state.json"),
                    doctest::Contains("state.json: sample_rng: expected unsigned 64-bit state words, got 1.40516e+20"));
}

TEST_CASE("train-rl state: round trip and hostile counters") {
  learn::RlTrainState s;
  s.next_episode = 3;
  s.sim_steps = 400;
  s.recent = {0, 1};
  s.bytes = {{"planner_log.csv", 10}, {"rl_log.csv", 20}};
  const std::string text = learn::rl_train_state_text(s);
  CHECK(learn::parse_rl_train_state(text, "s.json").sim_steps == 400);
  CHECK_THROWS_WITH(learn::parse_rl_train_state(replaced(text, "\"sim_steps\": 400", "\"sim_steps\": -1"), "s.json"),
                    doctest::Contains("s.json: sim_steps: expected an integer in [0, 9007199254740992], got -1"));
  CHECK_THROWS_WITH(learn::parse_rl_train_state(replaced(text, "1\n  ]", "7\n  ]"), "s.json"),
                    doctest::Contains("s.json: recent: expected an integer in [0, 1], got 7"));
  CHECK_THROWS_WITH(learn::parse_rl_train_state(learn::train_state_text({}), "s.json"),
                    doctest::Contains("s.json: format: expected \"interplay-train-rl-1\" (not a train-rl checkpoint)"));
}
