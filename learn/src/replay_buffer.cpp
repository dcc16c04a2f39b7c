#include "interplay/learn/replay_buffer.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "interplay/sim/hash.hpp"
#include "interplay/sim/observation.hpp"

namespace interplay::learn {

namespace {
constexpr int kFuture = sim::Trajectory::kSteps;
constexpr std::size_t kEgo = 11 * 5, kNb = 5 * 11 * 5, kEgoMap = 3 * 51 * 4, kNbMap = 5 * 3 * 51 * 4;
constexpr std::size_t kPlan = kFuture * 5, kTarget = 5 * kFuture * 3, kMask = 5 * kFuture;

std::size_t first_frame(const sim::EpisodeLog& log) { return static_cast<std::size_t>(std::max(0L, log.ego_first_frame)); }
// Frames with the ego present and at least one recorded step after them.
std::size_t count(const sim::EpisodeLog& log) {
  const std::size_t f = first_frame(log);
  return log.frames.size() > f + 1 ? log.frames.size() - f - 1 : 0;
}

const sim::AgentState* find(const sim::EpisodeFrame& f, sim::AgentId id) {
  const auto it = std::lower_bound(f.agents.begin(), f.agents.end(), id,
                                   [](const sim::AgentState& a, sim::AgentId v) { return a.id < v; });
  return it != f.agents.end() && it->id == id ? &*it : nullptr;
}

const sim::AgentState* ego_of(const sim::EpisodeFrame& f) {
  for (const auto& a : f.agents)
    if (a.is_ego) return &a;
  return nullptr;
}
}  // namespace

void ReplayBuffer::add(std::shared_ptr<const sim::Scenario> scenario, sim::EpisodeLog log) {
  add(std::move(scenario), std::move(log), 0);
}

void ReplayBuffer::add(std::shared_ptr<const sim::Scenario> scenario, sim::EpisodeLog log, int scenario_index) {
  for (auto& f : log.frames) f.plan.points.clear();
  const std::size_t n = count(log);
  cumulative_.push_back((cumulative_.empty() ? 0 : cumulative_.back()) + n);
  episodes_.push_back({std::move(scenario), std::move(log), scenario_index});
}

namespace {

// A byte writer/reader for episode records (little-endian, as the machine; files stay on it).
struct Writer {
  std::string buf;
  template <class T>
  void put(const T& v) {
    buf.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
};
struct Reader {
  const char* p;
  const char* end;
  std::size_t left() const { return static_cast<std::size_t>(end - p); }
  template <class T>
  T get() {
    if constexpr (std::is_same_v<T, bool>) {
      // A bool is read as a byte: any other value than 0 or 1 would be undefined behaviour.
      const auto b = get<std::uint8_t>();
      if (b > 1) throw std::runtime_error("a flag byte holds " + std::to_string(b) + ", expected 0 or 1");
      return b != 0;
    } else {
      if (left() < sizeof(T)) throw std::runtime_error("record ends early");
      T v;
      std::memcpy(&v, p, sizeof v);
      p += sizeof v;
      if constexpr (std::is_floating_point_v<T>)
        if (!std::isfinite(v)) throw std::runtime_error("a value is not finite (NaN or infinite)");
      return v;
    }
  }
};
constexpr std::uint32_t kRecordMagic = 0x49504550;  // "PEPI"

// The recorded fields of an agent, listed once for both the writer and the reader.
template <class F>
void agent_fields(sim::AgentState& a, F&& f) {
  f(a.id);
  f(a.is_ego);
  f(a.pose.position.x);
  f(a.pose.position.y);
  f(a.pose.heading_rad);
  f(a.speed_mps);
  f(a.accel_mps2);
  f(a.length_m);
  f(a.width_m);
  f(a.collision_length_m);
  f(a.collision_width_m);
  f(a.lane);
  f(a.s_m);
  f(a.d_m);
  f(a.flow);
}

std::uint64_t fnv(const std::string& s) { return sim::fnv1a64(s.data(), s.size()); }

// Bytes of one recorded agent, and the least a frame takes: counts read from a record are bounded
// by these before anything is allocated.
std::size_t agent_bytes() {
  sim::AgentState a;
  std::size_t n = 0;
  agent_fields(a, [&](auto& field) { n += sizeof field; });
  return n;
}
constexpr std::size_t kFrameBytes = sizeof(std::int64_t) + sizeof(double) + sizeof(std::uint8_t) + sizeof(std::uint32_t);

}  // namespace

void write_episode_record(std::ostream& out, const sim::EpisodeLog& log, int scenario_index) {
  Writer w;
  w.put(static_cast<std::int32_t>(scenario_index));
  w.put(log.seed);
  w.put(static_cast<std::int64_t>(log.ego_first_frame));
  w.put(static_cast<std::int32_t>(log.outcome));
  w.put(static_cast<std::int64_t>(log.ego_steps));
  w.put(static_cast<std::int64_t>(log.traffic_collisions));
  w.put(static_cast<std::uint64_t>(log.frames.size()));
  for (const sim::EpisodeFrame& f : log.frames) {
    w.put(static_cast<std::int64_t>(f.step));
    w.put(f.time_s);
    w.put(static_cast<std::uint8_t>(f.ego_present));
    w.put(static_cast<std::uint32_t>(f.agents.size()));
    for (sim::AgentState a : f.agents) agent_fields(a, [&](auto& field) { w.put(field); });
  }
  const std::uint64_t size = w.buf.size(), sum = fnv(w.buf);
  out.write(reinterpret_cast<const char*>(&kRecordMagic), sizeof kRecordMagic);
  out.write(reinterpret_cast<const char*>(&size), sizeof size);
  out.write(w.buf.data(), static_cast<std::streamsize>(w.buf.size()));
  out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
}

void read_episode_records(const std::filesystem::path& file, std::size_t count,
                          const std::vector<std::shared_ptr<const sim::Scenario>>& scenarios, ReplayBuffer& buffer) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open the replay buffer");
  std::error_code ec;
  const std::uintmax_t file_size = std::filesystem::file_size(file, ec);
  if (ec) throw std::runtime_error(file.string() + ": cannot read the replay buffer: " + ec.message());
  for (std::size_t k = 0; k < count; ++k) {
    const auto at = static_cast<std::uintmax_t>(in.tellg());
    const std::string where = file.string() + ": episode record " + std::to_string(k + 1) + " (byte " + std::to_string(at) + ")";
    std::uint32_t magic = 0;
    std::uint64_t size = 0;
    if (!in.read(reinterpret_cast<char*>(&magic), sizeof magic) || magic != kRecordMagic ||
        !in.read(reinterpret_cast<char*>(&size), sizeof size))
      throw std::runtime_error(where + ": missing or corrupt (expected " + std::to_string(count) + " records)");
    const std::uintmax_t body_at = at + sizeof magic + sizeof size;
    if (size > file_size - std::min(file_size, body_at))
      throw std::runtime_error(where + ": claims " + std::to_string(size) + " bytes, the file has " +
                               std::to_string(file_size - std::min(file_size, body_at)) + " left (truncated or corrupt)");
    std::string body(size, '\0');
    std::uint64_t sum = 0;
    if (!in.read(body.data(), static_cast<std::streamsize>(size)) || !in.read(reinterpret_cast<char*>(&sum), sizeof sum))
      throw std::runtime_error(where + ": truncated");
    if (sum != fnv(body)) throw std::runtime_error(where + ": checksum mismatch (corrupt)");
    try {
      Reader r{body.data(), body.data() + body.size()};
      const auto si = r.get<std::int32_t>();
      if (si < 0 || static_cast<std::size_t>(si) >= scenarios.size()) throw std::runtime_error("unknown scenario index");
      sim::EpisodeLog log;
      log.seed = r.get<std::uint64_t>();
      log.scenario = scenarios[static_cast<std::size_t>(si)]->name;
      log.ego_first_frame = r.get<std::int64_t>();
      const auto outcome = r.get<std::int32_t>();
      if (outcome < 0 || outcome > static_cast<std::int32_t>(sim::EpisodeEvent::kTimeout))
        throw std::runtime_error("unknown outcome " + std::to_string(outcome));
      log.outcome = static_cast<sim::EpisodeEvent>(outcome);
      log.ego_steps = r.get<std::int64_t>();
      log.traffic_collisions = r.get<std::int64_t>();
      if (log.ego_steps < 0 || log.traffic_collisions < 0) throw std::runtime_error("negative counts");
      const auto frames = r.get<std::uint64_t>();
      if (frames > r.left() / kFrameBytes) throw std::runtime_error(std::to_string(frames) + " frames do not fit in the record");
      if (log.ego_first_frame < -1 || log.ego_first_frame > static_cast<std::int64_t>(frames))
        throw std::runtime_error("the ego's first frame " + std::to_string(log.ego_first_frame) + " is outside the " +
                                 std::to_string(frames) + " frames");
      log.frames.resize(frames);
      const std::size_t per_agent = agent_bytes();
      const std::size_t lanes = scenarios[static_cast<std::size_t>(si)]->graph.lanes().size();
      for (sim::EpisodeFrame& f : log.frames) {
        f.step = r.get<std::int64_t>();
        f.time_s = r.get<double>();
        f.ego_present = r.get<std::uint8_t>() != 0;
        const auto agents = r.get<std::uint32_t>();
        if (agents > r.left() / per_agent) throw std::runtime_error(std::to_string(agents) + " agents do not fit in the record");
        f.agents.resize(agents);
        for (std::size_t i = 0; i < f.agents.size(); ++i) {
          sim::AgentState& a = f.agents[i];
          agent_fields(a, [&](auto& field) { field = r.get<std::remove_reference_t<decltype(field)>>(); });
          // Frames are searched by id (lower_bound): the writer stores them sorted.
          if (i > 0 && !(f.agents[i - 1].id < a.id)) throw std::runtime_error("agents not sorted by id");
          if (a.lane < sim::kNoLane || a.lane >= static_cast<sim::LaneId>(lanes))
            throw std::runtime_error("lane " + std::to_string(a.lane) + " is not one of the scenario's " + std::to_string(lanes));
        }
      }
      if (r.left() != 0) throw std::runtime_error(std::to_string(r.left()) + " bytes after the last frame");
      buffer.add(scenarios[static_cast<std::size_t>(si)], std::move(log), si);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
  }
}

std::size_t ReplayBuffer::samples() const { return cumulative_.empty() ? 0 : cumulative_.back(); }

void ReplayBuffer::assemble(std::size_t e, std::size_t frame, TrainingBatch& b, int k) const {
  const Stored& st = episodes_[e];
  const sim::EpisodeLog& log = st.log;
  sim::Observation obs = sim::observe(log, frame, *st.scenario, 0.0);
  const auto slot = static_cast<std::size_t>(k);
  std::memcpy(b.ego_state.data() + slot * kEgo, obs.ego_state.data(), sizeof(float) * kEgo);
  std::memcpy(b.neighbors_state.data() + slot * kNb, obs.neighbors_state.data(), sizeof(float) * kNb);
  std::memcpy(b.ego_map.data() + slot * kEgoMap, obs.ego_map.data(), sizeof(float) * kEgoMap);
  std::memcpy(b.neighbors_map.data() + slot * kNbMap, obs.neighbors_map.data(), sizeof(float) * kNbMap);
  float* plan = b.plan.data() + slot * kPlan;
  float* target = b.target.data() + slot * kTarget;
  float* mask = b.mask.data() + slot * kMask;
  std::fill(plan, plan + kPlan, 0.0f);
  std::fill(target, target + kTarget, 0.0f);
  std::fill(mask, mask + kMask, 0.0f);
  const sim::AgentState* ego_now = ego_of(log.frames[frame]);
  if (!ego_now) return;
  // The ego's recorded future as the plan (x, y, yaw, speed, lateral speed in the ego frame at t);
  // past the episode's end it holds the last recorded state.
  sim::AgentState last = *ego_now;
  for (int t = 0; t < kFuture; ++t) {
    const std::size_t f = frame + 1 + static_cast<std::size_t>(t);
    if (f < log.frames.size())
      if (const sim::AgentState* a = ego_of(log.frames[f])) last = *a;
    const sim::Vec2 p = sim::to_ego_frame(obs.frame, last.pose.position);
    const double yaw = sim::wrap_angle(last.pose.heading_rad - obs.frame.heading_rad);
    float* q = plan + t * 5;
    q[0] = static_cast<float>(p.x);
    q[1] = static_cast<float>(p.y);
    q[2] = static_cast<float>(yaw);
    q[3] = static_cast<float>(last.speed_mps);
    q[4] = static_cast<float>(last.speed_mps * std::sin(yaw));  // lateral speed in the ego frame at t
  }
  // Targets: each neighbour slot's recorded future, valid while it exists and the episode lasts.
  for (int i = 0; i < sim::Observation::kNeighbors; ++i) {
    const sim::AgentId id = obs.neighbor_ids[static_cast<std::size_t>(i)];
    if (id < 0) continue;
    for (int t = 0; t < kFuture; ++t) {
      const std::size_t f = frame + 1 + static_cast<std::size_t>(t);
      if (f >= log.frames.size()) break;  // no leakage past the end
      const sim::AgentState* a = find(log.frames[f], id);
      if (!a) continue;
      const sim::Vec2 p = sim::to_ego_frame(obs.frame, a->pose.position);
      float* tg = target + (i * kFuture + t) * 3;
      tg[0] = static_cast<float>(p.x);
      tg[1] = static_cast<float>(p.y);
      tg[2] = static_cast<float>(sim::wrap_angle(a->pose.heading_rad - obs.frame.heading_rad));
      mask[i * kFuture + t] = 1.0f;
    }
  }
}

TrainingBatch ReplayBuffer::sample(int batch, sim::Rng& rng) const {
  TrainingBatch b;
  b.size = batch;
  const auto B = static_cast<std::size_t>(batch);
  b.ego_state.resize(B * kEgo);
  b.neighbors_state.resize(B * kNb);
  b.ego_map.resize(B * kEgoMap);
  b.neighbors_map.resize(B * kNbMap);
  b.plan.resize(B * kPlan);
  b.target.resize(B * kTarget);
  b.mask.resize(B * kMask);
  const std::size_t total = samples();
  if (total == 0) return b;
  for (int k = 0; k < batch; ++k) {
    const std::size_t pick = rng.below(total);
    const std::size_t e = static_cast<std::size_t>(std::upper_bound(cumulative_.begin(), cumulative_.end(), pick) - cumulative_.begin());
    const std::size_t before = e == 0 ? 0 : cumulative_[e - 1];
    assemble(e, first_frame(episodes_[e].log) + (pick - before), b, k);
  }
  return b;
}

}  // namespace interplay::learn
