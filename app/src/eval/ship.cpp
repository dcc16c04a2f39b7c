#include "eval/ship.hpp"

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include "interplay/sim/files.hpp"
#include "eval/training_runs.hpp"
#include "view/plot.hpp"

namespace interplay::app {

namespace fs = std::filesystem;

namespace {


// "train/ours-seed3" -> 3 (the plan names its seeds "seed<N>").
int seed_number(const std::string& label) { return std::stoi(label.substr(label.rfind("seed") + 4)); }

// The last row's success_rate of a planner log (train and train-rl both write the column); -1 when
// the log has no episode yet.
double final_success(const fs::path& planner_log) {
  const auto cols = read_csv_columns(planner_log);
  const auto it = cols.find("success_rate");
  return it == cols.end() || it->second.empty() ? -1.0 : it->second.back();
}

std::string pct(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.1f %%", 100.0 * x);
  return b;
}

std::string fmt(const char* f, double x) {
  char b[64];
  std::snprintf(b, sizeof b, f, x);
  return b;
}

std::string joined(const std::vector<std::string>& args) {
  std::string s;
  for (const auto& a : args) s += (s.empty() ? "" : " ") + a;
  return s;
}

void copy_into(const fs::path& from, const fs::path& to) {
  sim::make_folder(to.parent_path());
  sim::write_file_atomic(to, sim::read_file(from));
}

// --- SHA-256 (FIPS 180-4) ---
constexpr std::array<std::uint32_t, 64> kK = {
    0x428a2f98, 0x71374491, 0xb5c0fbcf, 0xe9b5dba5, 0x3956c25b, 0x59f111f1, 0x923f82a4, 0xab1c5ed5, 0xd807aa98, 0x12835b01, 0x243185be,
    0x550c7dc3, 0x72be5d74, 0x80deb1fe, 0x9bdc06a7, 0xc19bf174, 0xe49b69c1, 0xefbe4786, 0x0fc19dc6, 0x240ca1cc, 0x2de92c6f, 0x4a7484aa,
    0x5cb0a9dc, 0x76f988da, 0x983e5152, 0xa831c66d, 0xb00327c8, 0xbf597fc7, 0xc6e00bf3, 0xd5a79147, 0x06ca6351, 0x14292967, 0x27b70a85,
    0x2e1b2138, 0x4d2c6dfc, 0x53380d13, 0x650a7354, 0x766a0abb, 0x81c2c92e, 0x92722c85, 0xa2bfe8a1, 0xa81a664b, 0xc24b8b70, 0xc76c51a3,
    0xd192e819, 0xd6990624, 0xf40e3585, 0x106aa070, 0x19a4c116, 0x1e376c08, 0x2748774c, 0x34b0bcb5, 0x391c0cb3, 0x4ed8aa4a, 0x5b9cca4f,
    0x682e6ff3, 0x748f82ee, 0x78a5636f, 0x84c87814, 0x8cc70208, 0x90befffa, 0xa4506ceb, 0xbef9a3f7, 0xc67178f2};

std::uint32_t rotr(std::uint32_t x, int n) { return (x >> n) | (x << (32 - n)); }

void compress(std::array<std::uint32_t, 8>& h, const unsigned char* block) {
  std::uint32_t w[64];
  for (int t = 0; t < 16; ++t)
    w[t] = (std::uint32_t(block[4 * t]) << 24) | (std::uint32_t(block[4 * t + 1]) << 16) | (std::uint32_t(block[4 * t + 2]) << 8) |
           std::uint32_t(block[4 * t + 3]);
  for (int t = 16; t < 64; ++t) {
    const std::uint32_t s0 = rotr(w[t - 15], 7) ^ rotr(w[t - 15], 18) ^ (w[t - 15] >> 3);
    const std::uint32_t s1 = rotr(w[t - 2], 17) ^ rotr(w[t - 2], 19) ^ (w[t - 2] >> 10);
    w[t] = w[t - 16] + s0 + w[t - 7] + s1;
  }
  std::uint32_t a = h[0], b = h[1], c = h[2], d = h[3], e = h[4], f = h[5], g = h[6], k = h[7];
  for (int t = 0; t < 64; ++t) {
    const std::uint32_t t1 = k + (rotr(e, 6) ^ rotr(e, 11) ^ rotr(e, 25)) + ((e & f) ^ (~e & g)) + kK[t] + w[t];
    const std::uint32_t t2 = (rotr(a, 2) ^ rotr(a, 13) ^ rotr(a, 22)) + ((a & b) ^ (a & c) ^ (b & c));
    k = g;
    g = f;
    f = e;
    e = d + t1;
    d = c;
    c = b;
    b = a;
    a = t1 + t2;
  }
  h[0] += a, h[1] += b, h[2] += c, h[3] += d, h[4] += e, h[5] += f, h[6] += g, h[7] += k;
}

}  // namespace

std::string sha256_hex(const std::string& bytes) {
  std::array<std::uint32_t, 8> h = {0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a, 0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  const std::size_t n = bytes.size();
  std::size_t i = 0;
  for (; i + 64 <= n; i += 64) compress(h, p + i);
  // The tail, the 0x80 byte, zeros and the bit length (big-endian) in one or two blocks.
  unsigned char last[128] = {};
  const std::size_t rest = n - i;
  std::copy(p + i, p + n, last);
  last[rest] = 0x80;
  const std::size_t blocks = rest + 1 + 8 <= 64 ? 1 : 2;
  const std::uint64_t bits = static_cast<std::uint64_t>(n) * 8u;
  for (int b = 0; b < 8; ++b) last[blocks * 64 - 1 - b] = static_cast<unsigned char>(bits >> (8 * b));
  for (std::size_t b = 0; b < blocks; ++b) compress(h, last + 64 * b);
  std::string hex;
  char buf[9];
  for (std::uint32_t v : h) {
    std::snprintf(buf, sizeof buf, "%08x", v);
    hex += buf;
  }
  return hex;
}

std::string sha256_file(const fs::path& file) { return sha256_hex(sim::read_file(file)); }

int shipped_seed(std::vector<std::pair<int, double>> seeds) {
  if (seeds.empty()) throw std::invalid_argument("shipped_seed: no seeds");
  std::sort(seeds.begin(), seeds.end(), [](const auto& a, const auto& b) { return a.second != b.second ? a.second < b.second : a.first < b.first; });
  const std::size_t n = seeds.size();
  std::set<double> middle{seeds[(n - 1) / 2].second, seeds[n / 2].second};
  int best = -1;
  for (const auto& [seed, rate] : seeds)
    if (middle.count(rate) && (best < 0 || seed < best)) best = seed;
  return best;
}

std::vector<ShippingChoice> shipping_choices(const ExperimentPlan& plan) {
  std::vector<ShippingChoice> out;
  std::set<fs::path> seen;
  for (const MethodRun& run : plan.methods) {
    if (run.training.empty() || run.training.front().empty() || !seen.insert(run.training.front()).second) continue;
    ShippingChoice c;
    c.method = run.id;
    c.label = run.label;
    c.rl = run.rl;
    for (std::size_t s = 0; s < run.training.size(); ++s) {
      const int seed = seed_number(run.seeds[s]);
      if (!fs::exists(run.training[s] / kDoneMarker)) c.unfinished.push_back(seed);
      const double rate = final_success(run.training[s] / "planner_log.csv");
      if (rate >= 0.0) c.seeds.emplace_back(seed, rate);
    }
    if (c.unfinished.empty() && c.seeds.size() == run.training.size()) {
      c.shipped = shipped_seed(c.seeds);
      for (std::size_t s = 0; s < run.training.size(); ++s)
        if (seed_number(run.seeds[s]) == c.shipped) {
          c.product = run.products[s];
          c.training = run.training[s];
        }
    }
    out.push_back(c);
  }
  return out;
}

std::string shipping_markdown(const std::vector<ShippingChoice>& choices) {
  std::ostringstream md;
  md << "| Method | final training success per seed | shipped seed |\n|---|---|---|\n";
  for (const auto& c : choices) {
    md << "| " << c.label << " | ";
    for (std::size_t k = 0; k < c.seeds.size(); ++k) {
      const bool ship = c.seeds[k].first == c.shipped;
      md << (k ? ", " : "") << (ship ? "**" : "") << "seed " << c.seeds[k].first << ": " << pct(c.seeds[k].second)
         << (std::find(c.unfinished.begin(), c.unfinished.end(), c.seeds[k].first) != c.unfinished.end() ? " (training)" : "")
         << (ship ? "**" : "");
    }
    md << " | " << (c.shipped >= 0 ? std::to_string(c.shipped) : "– (not every seed is trained)") << " |\n";
  }
  md << "\nFinal training success: `success_rate` in the last row of the run's planner_log.csv (success over the last 60 "
        "training episodes). The rule (models/README.md), fixed before any test result: the seed with the median final "
        "training success, the lower seed on ties or between two middle ones. Test results play no part.\n";
  return md.str();
}

nlohmann::json shipping_json(const std::vector<ShippingChoice>& choices) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& c : choices) {
    nlohmann::json seeds = nlohmann::json::array();
    for (const auto& [seed, rate] : c.seeds) seeds.push_back({{"seed", seed}, {"final_success", rate}});
    nlohmann::json j{{"method", c.method}, {"seeds", seeds}, {"unfinished", c.unfinished}};
    j["shipped_seed"] = c.shipped >= 0 ? nlohmann::json(c.shipped) : nlohmann::json();
    a.push_back(j);
  }
  return a;
}

fs::path shipped_name(const std::string& method, bool rl) {
  if (rl) return fs::path("rl") / (method + ".policy.pt");
  if (method == "ours") return "interplay.ipred";
  return fs::path("ablations") / (method + ".ipred");
}

std::vector<fs::path> ship_models(const ExperimentPlan& plan, const std::string& config_file, const fs::path& run, const fs::path& dest) {
  const auto choices = shipping_choices(plan);
  if (choices.empty()) throw std::runtime_error("--ship: the experiment trains nothing (every method is fixed or has nothing to train)");
  std::string missing;
  for (const auto& c : choices)
    if (c.shipped < 0) {
      missing += (missing.empty() ? "" : "; ") + c.method + ":";
      for (int s : c.unfinished) missing += " seed" + std::to_string(s);
    }
  if (!missing.empty()) throw std::runtime_error("--ship: not every training is done (" + missing + "); run the experiment to the end first");
  const auto training = summarise_training(plan, run);
  std::vector<fs::path> files;
  nlohmann::json cards = nlohmann::json::array();
  std::ostringstream md;
  md << "# Model cards (generated)\n\nWritten by `interplay experiment " << config_file << " -o " << run.string() << " --ship "
     << dest.string() << "` from the run's folders and logs; models/README.md says what each file is.\n";
  for (const auto& c : choices) {
    const TrainingRunSummary* t = nullptr;
    for (const auto& r : training)
      if (r.dir == c.training) t = &r;
    if (!t) throw std::logic_error("--ship: no training summary for " + c.training.string());
    const fs::path name = shipped_name(c.method, c.rl);
    const std::string stem = name.filename().string().substr(0, name.filename().string().find('.'));
    const fs::path side = name.parent_path() / stem;
    copy_into(c.product, dest / name);
    files.push_back(dest / name);
    std::vector<std::string> logs = {"config.yaml", "planner_log.csv", c.rl ? "rl_log.csv" : "predictor_log.csv"};
    for (const std::string& f : logs) {
      const fs::path to = dest / (side.string() + "." + f);
      copy_into(c.training / f, to);
      files.push_back(to);
    }
    // The shipped run's own curves (Figure 5 draws every seed's): success over the last 60
    // episodes, and for a predictor ADE and FDE over the gradient steps.
    {
      auto p = read_csv_columns(c.training / "planner_log.csv");
      Series success{c.label + ", seed " + std::to_string(c.shipped), p["episodes"], p["success_rate"], palette(0), false, {}, {}};
      const fs::path png = dest / (side.string() + ".success.png");
      plot_lines({success}, {"Training success (last 60 episodes)", "episodes", "success rate", 0.0, 1.0, false, 640, 400}, png);
      files.push_back(png);
      if (!c.rl) {
        auto e = read_csv_columns(c.training / "predictor_log.csv");
        Series ade{"ADE", e["steps"], e["ADE"], palette(0), false, {}, {}}, fde{"FDE", e["steps"], e["FDE"], palette(1), false, {}, {}};
        const fs::path err = dest / (side.string() + ".error.png");
        plot_lines({ade, fde}, {"Prediction error over training", "gradient steps", "metres (log scale)", 0.0, 0.0, true, 640, 400}, err);
        files.push_back(err);
      }
    }
    const std::string sha = sha256_file(dest / name);
    const ExperimentJob* job = nullptr;
    for (const auto& j : plan.jobs)
      if (j.id == t->job_id) job = &j;
    std::string seeds;
    for (const auto& [seed, rate] : c.seeds)
      seeds += (seeds.empty() ? "" : ", ") + std::string(seed == c.shipped ? "**" : "") + std::to_string(seed) + ": " + pct(rate) + (seed == c.shipped ? "**" : "");
    std::string sittings;
    for (double s : t->sitting_s) sittings += (sittings.empty() ? "" : " + ") + fmt("%.0f", s);
    std::string machines;
    for (const auto& m : t->machines) machines += (machines.empty() ? "" : "; ") + m;
    std::string commits;
    for (const auto& m : t->commits) commits += (commits.empty() ? "" : ", ") + m;
    if (t->sittings_with_commit < t->sittings)
      commits += (commits.empty() ? "" : "; ") + std::to_string(t->sittings - t->sittings_with_commit) + " sittings before the logs named the commit";
    md << "\n## " << c.label << ": `" << name.string() << "`\n\n| item | value |\n|---|---|\n";
    md << "| file | `" << name.string() << "`, " << fs::file_size(dest / name) << " bytes |\n";
    md << "| sha256 | `" << sha << "` |\n";
    md << "| seed | " << c.shipped << ", by the rule (final training success per seed: " << seeds << ") |\n";
    md << "| command | `interplay experiment " << config_file << " -o " << run.string() << "`, whose job for this run is `interplay "
       << (job ? joined(job->args) : "?") << "`";
    if (job && t->sittings > 1) md << "; sittings 2–" << t->sittings << " continued it with `interplay " << joined(job->resume_args) << "`";
    md << " |\n";
    md << "| configuration | `" << side.string() << ".config.yaml` (the run's config.yaml) |\n";
    md << "| code | " << (commits.empty() ? "not in the logs" : commits) << " |\n";
    md << "| machine | " << (machines.empty() ? "not in the run's log" : machines) << " |\n";
    md << "| wall time | " << fmt("%.0f s", t->wall_s) << " = " << fmt("%.2f h", t->wall_s / 3600.0) << " in " << t->sittings
       << (t->sittings == 1 ? " sitting" : " sittings") << (t->sittings > 1 ? " (" + sittings + " s)" : "") << " |\n";
    md << "| length | " << t->episodes << " episodes, " << t->sim_steps << " simulator steps, " << t->gradient_steps
       << (c.rl ? " updates" : " gradient steps") << " |\n";
    md << "| training success | " << pct(t->early.success) << " over episodes " << t->early.first << "–" << t->early.last << ", "
       << pct(t->late.success) << " over " << t->late.first << "–" << t->late.last << " (collisions " << pct(t->early.collision) << ", "
       << pct(t->late.collision) << ") |\n";
    if (t->has_error) md << "| final ADE / FDE | " << fmt("%.3f m", t->final_ade) << " / " << fmt("%.3f m", t->final_fde) << " (the batches of the last 1000 gradient steps) |\n";
    md << "| curves | `" << side.string() << ".planner_log.csv` (success and collision per episode, success over the last 60), `" << side.string()
       << (c.rl ? ".rl_log.csv` (the learner's metrics)" : ".predictor_log.csv` (loss, learning rate, ADE, FDE per logged step)")
       << "; drawn in `" << side.string() << ".success.png`" << (c.rl ? "" : " and `" + side.string() + ".error.png`")
       << "; Figure 5 in docs/results.md draws every seed's |\n";
    nlohmann::json card{{"method", c.method},      {"file", name.string()},         {"sha256", sha},
                        {"bytes", fs::file_size(dest / name)},
                        {"seed", c.shipped},       {"seeds", shipping_json({c}).at(0).at("seeds")},
                        {"job", job ? job->args : std::vector<std::string>{}},
                        {"resume", job ? job->resume_args : std::vector<std::string>{}},
                        {"commits", t->commits},   {"machines", t->machines},       {"wall_s", t->wall_s},
                        {"sitting_s", t->sitting_s}, {"episodes", t->episodes},     {"sim_steps", t->sim_steps},
                        {"gradient_steps", t->gradient_steps}};
    if (t->has_error) card["final_error"] = {{"ade_m", t->final_ade}, {"fde_m", t->final_fde}};
    cards.push_back(card);
  }
  sim::write_file_atomic(dest / "cards.md", md.str());
  sim::write_file_atomic(dest / "cards.json", cards.dump(2) + "\n");
  files.push_back(dest / "cards.md");
  files.push_back(dest / "cards.json");
  return files;
}

std::size_t export_results(const ExperimentPlan& plan, const fs::path& run, const fs::path& dest) {
  std::size_t n = 0;
  const auto copy_rel = [&](const fs::path& from) {
    if (!fs::is_regular_file(from)) return;
    const fs::path rel = from.lexically_relative(run);
    if (rel.empty() || *rel.begin() == "..") throw std::logic_error("export: " + from.string() + " is not under " + run.string());
    copy_into(from, dest / rel);
    ++n;
  };
  for (const ExperimentJob& j : plan.jobs) {
    copy_rel(j.output / kDoneMarker);
    copy_rel(job_log_file(run, j.id));
    if (j.stage == "merge")
      for (const char* f : {"bench.json", "episodes.csv", "bench.md", "config.yaml"}) copy_rel(j.output / f);
    if (j.stage == "train")
      for (const char* f : {"config.yaml", "planner_log.csv", "predictor_log.csv", "rl_log.csv"}) copy_rel(j.output / f);
  }
  return n;
}

}  // namespace interplay::app
