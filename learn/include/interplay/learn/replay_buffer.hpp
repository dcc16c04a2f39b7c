#pragma once
// The replay buffer of online learning (paper Section III-C): episode logs in world coordinates,
// sampled as (episode, timestep) pairs and assembled into the predictor's training batch.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <memory>
#include <vector>

#include "interplay/sim/episode.hpp"
#include "interplay/sim/rng.hpp"

namespace interplay::learn {

/// A training batch in the paper's shapes, as contiguous float arrays (one copy into tensors).
struct TrainingBatch {
  int size = 0;
  std::vector<float> ego_state;        ///< (B, 11, 5)
  std::vector<float> neighbors_state;  ///< (B, 5, 11, 5)
  std::vector<float> ego_map;          ///< (B, 3, 51, 4)
  std::vector<float> neighbors_map;    ///< (B, 5, 3, 51, 4)
  std::vector<float> plan;             ///< (B, 30, 5): the ego's *recorded* future
  std::vector<float> target;           ///< (B, 5, 30, 3): the neighbours' recorded futures
  std::vector<float> mask;             ///< (B, 5, 30): 1 where a target is valid
};

class ReplayBuffer {
 public:
  /// Stores a finished episode (its per-step plans are dropped: the recorded motion is what counts).
  void add(std::shared_ptr<const sim::Scenario> scenario, sim::EpisodeLog log);
  std::size_t episodes() const { return episodes_.size(); }
  /// Timesteps that can be sampled (the ego present, at least one step of future).
  std::size_t samples() const;

  /// A batch of (episode, timestep) pairs drawn uniformly over all sampleable timesteps of all
  /// episodes. Futures never cross an episode's end: steps past it are padding (mask 0 for the
  /// targets; the plan holds the ego's last recorded state).
  TrainingBatch sample(int batch, sim::Rng& rng) const;
  /// The sample at one (episode, frame) (tests and evaluation).
  void assemble(std::size_t episode, std::size_t frame, TrainingBatch& out, int slot) const;

  struct Stored {
    std::shared_ptr<const sim::Scenario> scenario;
    sim::EpisodeLog log;
    int scenario_index = 0;  ///< which scenario of the run (for files)
  };
  void add(std::shared_ptr<const sim::Scenario> scenario, sim::EpisodeLog log, int scenario_index);
  const std::vector<Stored>& stored() const { return episodes_; }

 private:
  std::vector<Stored> episodes_;
  std::vector<std::size_t> cumulative_;  // sampleable timesteps up to and including each episode
};

/// Episode records for the run's buffer file: appended as episodes join, read back on resume.
/// Each record carries its own checksum, so a truncated or corrupt file is detected.
void write_episode_record(std::ostream& out, const sim::EpisodeLog& log, int scenario_index);
/// Reads the first `count` records of `file` into the buffer (scenarios by index); throws
/// std::runtime_error naming the file and record when it is shorter or corrupt.
void read_episode_records(const std::filesystem::path& file, std::size_t count,
                          const std::vector<std::shared_ptr<const sim::Scenario>>& scenarios, ReplayBuffer& buffer);

}  // namespace interplay::learn
