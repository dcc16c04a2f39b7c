#include "view/fig6.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "core/episodes.hpp"
#include "interplay/planner/candidates.hpp"
#include "interplay/planner/cost.hpp"
#include "interplay/sim/ego_driver.hpp"
#include "interplay/sim/observation.hpp"
#include "core/output.hpp"
#include "view/render.hpp"

namespace interplay::app {

namespace fs = std::filesystem;

namespace {

struct Scene {
  sim::EpisodeLog log;
  std::size_t frame = 0;
  sim::Observation obs;
  std::vector<planner::Candidate> plans;  ///< two: the assertive one, then the yielding one
  std::vector<std::string> labels;
};

// Per neighbour slot: the largest distance between its predicted futures under the two plans.
std::vector<double> differences(const sim::Prediction& p) {
  std::vector<double> d(sim::Prediction::kAgents, -1.0);
  for (int a = 0; a < sim::Prediction::kAgents; ++a) {
    if (!p.valid[static_cast<std::size_t>(a)]) continue;
    double m = 0.0;
    for (int t = 0; t < sim::Prediction::kSteps; ++t) {
      const float* f0 = p.at(0, a) + 3 * t;
      const float* f1 = p.at(1, a) + 3 * t;
      m = std::max(m, std::hypot(static_cast<double>(f0[0] - f1[0]), static_cast<double>(f0[1] - f1[1])));
    }
    d[static_cast<std::size_t>(a)] = m;
  }
  return d;
}

// The scene: the rule-based ego drives seed 0; among its states every 5 steps, the one where the
// interaction-aware model's futures differ most between the two plans. The plans: the candidate
// on the path closest to the goal with the largest acceleration (pass / merge) and the one on the
// ego's own path with the strongest braking (yield / wait).
Scene find_scene(const std::shared_ptr<const sim::Scenario>& sc, sim::Predictor& model, const std::vector<std::string>& labels) {
  sim::Episode ep(sc);
  ep.reset(0);
  const planner::PlannerParams params;
  Scene best;
  double best_diff = -1.0;
  long k = 0;
  while (!ep.done()) {
    ep.step(sim::rule_based_plan(ep.world()));
    if (++k % 5 != 0 || k < 10) continue;
    const std::size_t frame = ep.log().frames.size() - 1;
    const sim::Observation obs = sim::observe(ep.log(), frame, *sc, 120.0, true);
    const sim::EgoState ego = ep.world().ego_state();
    const auto cands = planner::generate_candidates(obs, ego, sc->graph, params.sampling);
    if (cands.size() < 3) continue;
    const auto goals = planner::path_goals(obs, sc->graph, sc->ego.goal_lane, sc->ego.goal, params.cost.route_length_m);
    int goal_path = 0;
    for (std::size_t p = 0; p < goals.size(); ++p)
      if (goals[p].goal_distance_m < goals[static_cast<std::size_t>(goal_path)].goal_distance_m) goal_path = static_cast<int>(p);
    const int own = std::max(0, planner::occupied_path(obs, ego.pose.position));
    const planner::Candidate *go = nullptr, *stop = nullptr;
    for (const auto& c : cands) {
      if (c.emergency) continue;
      if (c.path == goal_path && (!go || c.accel_option_mps2 > go->accel_option_mps2)) go = &c;
      if (c.path == own && (!stop || c.accel_option_mps2 < stop->accel_option_mps2)) stop = &c;
    }
    if (!go || !stop || go == stop) continue;
    const std::vector<planner::Candidate> two{*go, *stop};
    const sim::Prediction p = model.predict(obs, planner::to_plan_batch(two, obs.frame));
    const auto d = differences(p);
    const double m = *std::max_element(d.begin(), d.end());
    if (m > best_diff) {
      best_diff = m;
      best.frame = frame;
      best.obs = obs;
      best.plans = two;
    }
  }
  best.log = ep.log();
  best.labels = labels;
  return best;
}

std::vector<sim::Vec2> line_of(const planner::Candidate& c) {
  std::vector<sim::Vec2> out;
  for (const auto& q : c.trajectory.points) out.push_back({q.x_m, q.y_m});
  return out;
}

}  // namespace

std::vector<fs::path> write_fig6(const std::vector<std::string>& scenarios, const std::string& model_file,
                                 const std::string& no_interaction_file, const fs::path& out) {
  std::vector<fs::path> files;
  if (model_file.empty()) return files;
  auto model = make_predictor("neural:" + model_file);
  std::unique_ptr<sim::Predictor> plain = no_interaction_file.empty() ? nullptr : make_predictor("neural:" + no_interaction_file);
  std::ostringstream md;
  md << "# Figure 6: interactive prediction\n\nEach agent's largest distance between its predicted futures under the two ego plans "
        "(3 s horizon). The interaction-aware model should move only the agents in conflict with the ego; the model without "
        "interaction predicts the same future for every plan.\n\n";
  for (const std::string& file : scenarios) {
    const auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(file));
    std::vector<std::string> labels;
    if (sc->name == "intersection") labels = {"pass", "yield"};
    else if (sc->name == "merge") labels = {"merge", "wait"};
    else continue;
    const Scene s = find_scene(sc, *model, labels);
    if (s.plans.size() != 2) continue;
    md << "## " << sc->name << " (seed 0, step " << s.log.frames[s.frame].step << ")\n\n| agent |";
    std::vector<std::pair<std::string, sim::Predictor*>> models{{"", model.get()}};
    if (plain) models.push_back({"_no_interaction", plain.get()});
    for (const auto& [suffix, m] : models) md << (suffix.empty() ? " interaction-aware (m) |" : " without interaction (m) |");
    md << "\n|---|" << (plain ? "---|---|" : "---|") << "\n";
    std::vector<std::vector<double>> diffs;
    for (const auto& [suffix, m] : models) {
      const sim::Prediction p = m->predict(s.obs, planner::to_plan_batch(s.plans, s.obs.frame));
      diffs.push_back(differences(p));
      for (int k = 0; k < 2; ++k) {
        RenderOptions o;
        o.title = "Fig. 6 " + sc->name + ": " + s.labels[static_cast<std::size_t>(k)];
        o = scene_from_log(s.log, s.frame, o);
        o.trails.clear();
        o.plan = line_of(s.plans[static_cast<std::size_t>(k)]);
        o.candidates = {line_of(s.plans[static_cast<std::size_t>(1 - k)])};
        const double c = std::cos(s.obs.frame.heading_rad), sn = std::sin(s.obs.frame.heading_rad);
        std::ostringstream sub;
        sub << (suffix.empty() ? "interaction-aware" : "no interaction") << "; change between plans:";
        for (int a = 0; a < sim::Prediction::kAgents; ++a) {
          if (!p.valid[static_cast<std::size_t>(a)]) continue;
          std::vector<sim::Vec2> line;
          const float* f = p.at(k, a);
          for (int t = 0; t < sim::Prediction::kSteps; ++t)
            line.push_back({s.obs.frame.position.x + c * f[3 * t] - sn * f[3 * t + 1], s.obs.frame.position.y + sn * f[3 * t] + c * f[3 * t + 1]});
          o.predictions.push_back(line);
          char b[64];
          std::snprintf(b, sizeof b, " %d: %.1f m", s.obs.neighbor_ids[static_cast<std::size_t>(a)], diffs.back()[static_cast<std::size_t>(a)]);
          sub << b;
        }
        o.subtitle = sub.str();
        const fs::path f = out / ("fig6_" + sc->name + "_" + s.labels[static_cast<std::size_t>(k)] + suffix + ".png");
        render_scenario(*sc, o, f);
        files.push_back(f);
      }
    }
    for (int a = 0; a < sim::Prediction::kAgents; ++a) {
      if (diffs[0][static_cast<std::size_t>(a)] < 0.0) continue;
      md << "| car " << s.obs.neighbor_ids[static_cast<std::size_t>(a)] << " |";
      for (const auto& d : diffs) {
        char b[32];
        std::snprintf(b, sizeof b, " %.2f |", d[static_cast<std::size_t>(a)]);
        md << b;
      }
      md << "\n";
    }
    md << "\nPlans: \"" << s.labels[0] << "\" = the candidate towards the goal with the largest acceleration ("
       << s.plans[0].accel_option_mps2 << " m/s²), \"" << s.labels[1] << "\" = the ego's own path with the strongest braking ("
       << s.plans[1].accel_option_mps2 << " m/s²). The scene: the rule-based ego's state, every 5 steps, where the interaction-aware "
       << "model's futures differ most between the plans.\n\n";
  }
  if (files.empty()) return files;
  write_file((out / "fig6.md").string(), md.str());
  files.push_back(out / "fig6.md");
  return files;
}

}  // namespace interplay::app
