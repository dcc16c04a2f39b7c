// `interplay run`: seeded episodes of one scenario file, a summary, pictures of the first episode.

#include <unistd.h>

#include <cstdio>
#include <optional>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "core/episodes.hpp"
#include "interplay/sim/files.hpp"
#include "interplay/sim/fcd.hpp"
#include "interplay/sim/scenario.hpp"
#include "core/paths.hpp"
#include "core/process.hpp"
#include "view/render.hpp"
#include "view/replay.hpp"
#include "core/settings.hpp"
#include "eval/stats.hpp"

namespace interplay::app {

namespace {

struct RunOpts {
  std::string file;
  std::uint64_t seed = 0;
  int episodes = 1;
  int workers = 0;
  std::string render_out, frames_dir, out_dir, trajectories_out, replay_out, video_out;
  std::vector<std::string> compare;
  int frame_every = 5;
  std::string driver = "planner", predictor = "neural", model, device = "cpu", world = "interplay";
  long render_at = -1;
  RenderOptions render;
  ConfigOptions config;
};

// Pictures of the first episode: one frame (`--render`, optionally `--at`) and/or every N steps.
void draw(const RunOpts& r, const sim::Scenario& sc, const sim::EpisodeLog& first, const std::vector<PlanTrace>& traces,
          const std::string& label) {
  auto frame_at = [&](long step) {
    const long f = first.ego_first_frame + std::max(0L, step);
    return static_cast<std::size_t>(std::min<long>(f, static_cast<long>(first.frames.size()) - 1));
  };
  auto with_trace = [&](std::size_t frame, RenderOptions base) {
    const PlanTrace* best = nullptr;
    for (const auto& t : traces)
      if (t.frame <= frame) best = &t;
    if (best) add_plan_trace(*best, base);
    return base;
  };
  if (!r.render_out.empty()) {
    const std::size_t frame = r.render_at >= 0 ? frame_at(r.render_at) : first.frames.size() - 1;
    RenderOptions o = scene_from_log(first, frame, with_trace(frame, r.render));
    o.subtitle = "seed " + std::to_string(first.seed) + ", step " + std::to_string(frame - first.ego_first_frame) + ": " +
                 sim::to_string(first.outcome) + " after " + std::to_string(first.ego_steps) + " steps (" + label + ")";
    render_scenario(sc, o, r.render_out);
  }
  if (!r.frames_dir.empty()) {
    sim::make_folder(r.frames_dir);
    int n = 0;
    for (std::size_t k = static_cast<std::size_t>(std::max(0L, first.ego_first_frame)); k < first.frames.size();
         k += static_cast<std::size_t>(r.frame_every)) {
      RenderOptions o = scene_from_log(first, k, with_trace(k, r.render));
      o.subtitle = "seed " + std::to_string(first.seed) + ", t = " + std::to_string(first.frames[k].time_s).substr(0, 5) + " s";
      char name[32];
      std::snprintf(name, sizeof name, "frame_%05d.png", n++);
      render_scenario(sc, o, std::filesystem::path(r.frames_dir) / name);
    }
  }
}

}  // namespace

void add_run(CLI::App& cli, Commands& c) {
  auto r = std::make_shared<RunOpts>();
  auto* cmd = cli.add_subcommand("run", "run seeded episodes of a scenario file");
  shipped_data(cmd->add_option("scenario", r->file, "scenario YAML")->required());
  cmd->add_option("--seed", r->seed, "seed of the first episode (episode k uses seed + k)")->check(seed_validator());
  cmd->add_option("--episodes", r->episodes, "number of episodes")->check(CLI::Range(1, 1000000));
  cmd->add_option("--workers", r->workers, "worker threads (default: all cores)")->check(CLI::Range(1, 256));
  cmd->add_option("--render", r->render_out, "picture of the first episode's last step with trails (.svg/.png)");
  cmd->add_option("--at", r->render_at, "draw this step (since the ego appeared) instead of the last")->check(CLI::Range(0L, 100000L));
  cmd->add_option("--frames", r->frames_dir, "write PNG frames of the first episode into this folder");
  cmd->add_option("--frame-every", r->frame_every, "steps between frames")->check(CLI::Range(1, 1000));
  cmd->add_option("--trajectories", r->trajectories_out,
                  "CSV of every vehicle's state at every step of the first episode (docs/traffic.md)");
  cmd->add_option("--replay", r->replay_out, "a self-contained HTML replay of the first episode (open it in a browser)");
  cmd->add_option("--compare", r->compare,
                  "with --replay: the same flow with other predictors side by side (cvtr, oracle, neural, or a model file; repeatable)");
  cmd->add_option("--video", r->video_out, "a video of the first episode (.mp4, .webm or .gif; needs ffmpeg), one frame per --frame-every steps");
  cmd->add_option("--driver", r->driver, "who drives the ego")->check(CLI::IsMember({"planner", "rule"}));
  cmd->add_option("--predictor", r->predictor,
                  "the planner's predictor (default: neural with the shipped model); oracle: privileged, every candidate's true futures from a fork of the world")
      ->check(CLI::IsMember({"cvtr", "oracle", "neural"}));
  cmd->add_option("--model", r->model, "neural: a checkpoint (.ipred) or reference weights (.json); default models/interplay.ipred");
  cmd->add_option("--world", r->world, "whose traffic: interplay (its own) or sumo (Eclipse SUMO's, the ego placed as SMARTS places it; docs/sumo-world.md)")
      ->check(CLI::IsMember(world_names()));
  cmd->add_option("--device", r->device, "neural: cpu (or cuda where LibTorch has it)");
  cmd->add_option("-o,--out", r->out_dir, "folder for run.json (the result) and config.yaml (the merged configuration)");
  r->config.add_to(cmd);
  r->config.alias(cmd, "--execution", "execution.mode", "ego execution model: bicycle or target-pose");
  r->config.alias(cmd, "--scheme", "world.scheme", "IDM update scheme: ballistic, euler or ballistic_clamped (SUMO's IDM)");
  r->config.alias(cmd, "--replan-every", "replan_every", "steps between plans");
  add_render_flags(cmd, r->render);
  c.add(cmd, [r, &out = c.out, &log = c.log] {
    RunSettings settings;
    r->config.apply(sim::describe(settings));
    auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(r->file));
    std::vector<std::uint64_t> seeds;
    for (int k = 0; k < r->episodes; ++k) seeds.push_back(r->seed + static_cast<std::uint64_t>(k));
    DriverSpec driver;
    driver.kind = r->driver == "rule" ? DriverSpec::Kind::kRuleBased : DriverSpec::Kind::kPlanner;
    driver.predictor = r->predictor == "neural" ? "neural:" + (r->model.empty() ? data_file("models/interplay.ipred").string() : r->model)
                                                : r->predictor;
    driver.device = r->device;
    driver.closed_loop = settings.driving;
    sim::EpisodeLog first;
    std::vector<PlanTrace> traces;
    if (driver.kind == DriverSpec::Kind::kPlanner) check_world_method(r->world, driver.predictor);
    const sim::ExternalTrafficFactory external = world_traffic(r->world, sc);
    if (!r->out_dir.empty()) {
      sim::make_folder(r->out_dir);
      log.open_folder(r->out_dir, std::to_string(r->workers > 0 ? r->workers : default_workers()) + " workers");
    }
    std::optional<Progress> progress;
    if (seeds.size() > 1) progress.emplace(log, "run", seeds.size());
    const auto results = run_episodes(sc, seeds, r->workers > 0 ? r->workers : default_workers(), settings.episode, driver,
                                      &first, 0, &traces, [&](std::size_t done) {
                                        if (progress) progress->update(done, "episodes");
                                      },
                                      external);
    if (progress) progress->finish();
    for (const auto& e : results) log.debug("seed " + std::to_string(e.seed) + ": " + e.reason);
    draw(*r, *sc, first, traces, driver.label());
    if (!r->replay_out.empty()) {
      std::vector<ReplayRun> runs{{driver.label(), first, traces}};
      for (const std::string& m : r->compare) {
        DriverSpec other = driver;
        other.kind = DriverSpec::Kind::kPlanner;
        other.predictor = m == "cvtr" || m == "oracle" ? m : "neural:" + (m == "neural" ? data_file("models/interplay.ipred").string() : m);
        check_world_method(r->world, other.predictor);
        ReplayRun rr{other.label(), {}, {}};
        (void)run_episodes(sc, {r->seed}, 1, settings.episode, other, &rr.log, 0, &rr.traces, {}, external);
        runs.push_back(std::move(rr));
      }
      write_replay(*sc, runs, settings.driving.planner.cost.weights, r->replay_out);
    }
    if (!r->video_out.empty()) {
      const std::string ext = std::filesystem::path(r->video_out).extension().string();
      if (ext != ".mp4" && ext != ".webm" && ext != ".gif")
        throw std::runtime_error("--video: " + r->video_out + ": expected a .mp4, .webm or .gif file");
      const std::string ffmpeg = find_on_path("ffmpeg");
      if (ffmpeg.empty())
        throw std::runtime_error("--video: ffmpeg is not installed (Debian: apt-get install ffmpeg); --frames DIR writes the PNG frames instead");
      // The frames as --frames writes them, into a temporary folder.
      const std::string dir = (std::filesystem::temp_directory_path() / ("interplay-video-" + std::to_string(::getpid()))).string();
      const std::string saved_render = r->render_out, saved_frames = r->frames_dir;
      r->render_out.clear();
      r->frames_dir = dir;
      draw(*r, *sc, first, traces, driver.label());
      r->render_out = saved_render;
      r->frames_dir = saved_frames;
      const std::string rate = std::to_string(10.0 / r->frame_every);
      std::vector<std::string> argv{ffmpeg, "-y", "-loglevel", "error", "-framerate", rate, "-i", dir + "/frame_%05d.png"};
      if (ext == ".gif") argv.insert(argv.end(), {"-vf", "scale=800:-1:flags=lanczos"});
      else argv.insert(argv.end(), {"-vf", "scale=trunc(iw/2)*2:trunc(ih/2)*2", "-pix_fmt", "yuv420p"});
      // ffmpeg writes a temporary beside the target (same extension: it picks the format from
      // it), renamed when complete: a killed or failed encode leaves no partial video.
      const std::filesystem::path video(r->video_out);
      const std::filesystem::path partial =
          video.parent_path() / (video.stem().string() + ".tmp" + std::to_string(::getpid()) + video.extension().string());
      argv.push_back(partial.string());
      const std::filesystem::path log = dir + ".log";
      const int rc = run_program(argv, log);
      std::filesystem::remove_all(dir);
      std::error_code ec;
      if (rc != 0) {
        std::filesystem::remove(partial, ec);
        throw std::runtime_error("--video: ffmpeg failed (exit " + std::to_string(rc) + "): see " + log.string());
      }
      std::filesystem::rename(partial, video, ec);
      if (ec) throw std::runtime_error(r->video_out + ": cannot write: " + ec.message());
      std::filesystem::remove(log);
    }
    if (!r->trajectories_out.empty()) {
      std::string csv = sim::fcd_csv_header();
      sim::append_fcd_csv(first, *sc, csv);
      write_file(r->trajectories_out, csv);
    }
    OutcomeStats stats;
    long traffic_collisions = 0;
    for (const auto& e : results) {
      stats.add(sim::to_string(e.outcome), e.time_s);
      traffic_collisions += e.traffic_collisions;
    }
    nlohmann::json j;
    j["scenario"] = sc->name;
    j["driver"] = driver.label();
    j["world"] = r->world;
    nlohmann::json eps = nlohmann::json::array();
    for (const auto& e : results)
      eps.push_back({{"seed", e.seed}, {"outcome", sim::to_string(e.outcome)}, {"steps", e.steps}, {"time_s", e.time_s},
                     {"traffic_collisions", e.traffic_collisions}, {"vehicles", e.vehicles}, {"log_hash", e.log_hash},
                     {"reason", e.reason}});
    j["episodes"] = eps;
    j["summary"] = stats.to_json();
    j["summary"]["traffic_collisions"] = traffic_collisions;
    if (!r->render_out.empty()) j["picture"] = r->render_out;
    if (!r->trajectories_out.empty()) j["trajectories"] = r->trajectories_out;
    if (!r->replay_out.empty()) j["replay"] = r->replay_out;
    if (!r->video_out.empty()) j["video"] = r->video_out;
    if (!r->out_dir.empty()) {
      sim::make_folder(r->out_dir);
      write_file((std::filesystem::path(r->out_dir) / "run.json").string(), j.dump(2) + "\n");
      write_file((std::filesystem::path(r->out_dir) / "config.yaml").string(),
                 "# merged configuration of this run\n" + sim::dump_yaml(sim::describe(settings), true));
    }
    out.emit(j, [&] {
      std::printf("%s%s: %zu episode%s, %s (seeds %llu..%llu)\n", sc->name.c_str(), r->world == "sumo" ? " (SUMO world)" : "",
                  results.size(), results.size() == 1 ? "" : "s", driver.label().c_str(), static_cast<unsigned long long>(r->seed),
                  static_cast<unsigned long long>(r->seed + results.size() - 1));
      if (results.size() <= 20)
        for (const auto& e : results)
          std::printf("  seed %-6llu %-13s %6.1f s  %3ld cars  %s\n", static_cast<unsigned long long>(e.seed),
                      sim::to_string(e.outcome), e.time_s, e.vehicles, e.reason.c_str());
      std::printf("summary: success %d/%d (%.1f%%)", stats.reached, stats.episodes, 100.0 * stats.success_rate());
      for (const auto& [k, n] : stats.outcomes)
        if (k != "reached_goal") std::printf(", %s %d", k.c_str(), n);
      if (stats.reached) std::printf(", mean time to goal %.1f s", stats.mean_time_to_goal_s());
      std::printf(", traffic-vs-traffic collisions %ld\n", traffic_collisions);
      if (!r->render_out.empty()) std::printf("wrote %s\n", r->render_out.c_str());
      if (!r->trajectories_out.empty()) std::printf("wrote %s\n", r->trajectories_out.c_str());
      if (!r->replay_out.empty()) std::printf("wrote %s (open it in a browser)\n", r->replay_out.c_str());
      if (!r->video_out.empty()) std::printf("wrote %s\n", r->video_out.c_str());
      if (!r->out_dir.empty()) std::printf("wrote %s/run.json, config.yaml\n", r->out_dir.c_str());
    });
    return 0;
  });
}

}  // namespace interplay::app
