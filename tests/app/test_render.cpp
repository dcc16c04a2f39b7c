#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "interplay/sim/scenario.hpp"
#include "png.hpp"
#include "view/render.hpp"
#include "eval/summary.hpp"

namespace fs = std::filesystem;
using namespace interplay;

TEST_CASE("smoke: every file in scenarios/ loads, validates and renders to SVG and PNG") {
  const fs::path dir = fs::path(INTERPLAY_SOURCE_DIR) / "scenarios";
  const fs::path out = fs::temp_directory_path() / "interplay_test_render";
  fs::create_directories(out);
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".yaml") continue;
    ++files;
    CAPTURE(entry.path().string());
    const sim::Scenario sc = sim::load_scenario(entry.path());
    CHECK(app::summary_text(sc).find(": OK - ") != std::string::npos);
    CHECK(app::summary_json(sc)["valid"] == true);
    app::RenderOptions opts;
    opts.conflict_zones = true;
    opts.vehicles.push_back({sc.graph.pose_at(sc.ego.route.back(), 1.0), 5.0, 2.0, false});
    const fs::path svg = out / (entry.path().stem().string() + ".svg");
    const fs::path png = out / (entry.path().stem().string() + ".png");
    app::render_scenario(sc, opts, svg);
    app::render_scenario(sc, opts, png);
    REQUIRE(fs::exists(svg));
    REQUIRE(fs::exists(png));
    CHECK(fs::file_size(svg) > 5000);
    CHECK(fs::file_size(png) > 5000);
    std::ifstream f(png, std::ios::binary);
    char magic[8] = {};
    f.read(magic, 8);
    CHECK(std::string(magic + 1, 3) == "PNG");
    std::ifstream s(svg);
    std::string head(200, '\0');
    s.read(head.data(), 200);
    CHECK(head.find("<svg") != std::string::npos);
  }
  CHECK(files >= 3);
}

TEST_CASE("render rejects an unknown picture format with the file name") {
  const sim::Scenario sc = sim::load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "overtake.yaml");
  CHECK_THROWS_WITH(app::render_scenario(sc, {}, "x.gif"), doctest::Contains("x.gif: unknown picture format"));
}

#include "core/episodes.hpp"

TEST_CASE("episodes in parallel: identical results and logs for 1 and 2 worker threads") {
  for (const char* name : {"intersection", "merge", "overtake"}) {
    auto sc = std::make_shared<const sim::Scenario>(
        sim::load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / (std::string(name) + ".yaml")));
    std::vector<std::uint64_t> seeds;
    for (std::uint64_t k = 0; k < 12; ++k) seeds.push_back(100 + k);
    const auto one = app::run_rule_based(sc, seeds, 1, {});
    const auto two = app::run_rule_based(sc, seeds, 2, {});
    REQUIRE(one.size() == two.size());
    for (std::size_t k = 0; k < one.size(); ++k) {
      CAPTURE(name);
      CAPTURE(k);
      CHECK(one[k].seed == two[k].seed);
      CHECK(one[k].log_hash == two[k].log_hash);
      CHECK(one[k].outcome == two[k].outcome);
      CHECK(one[k].steps == two[k].steps);
    }
  }
}

TEST_CASE("a rendered episode shows vehicles and trails") {
  auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "intersection.yaml"));
  sim::EpisodeLog log;
  app::run_rule_based(sc, {5}, 1, {}, &log, 0);
  REQUIRE(log.frames.size() > 10);
  const app::RenderOptions o = app::scene_from_log(log, log.frames.size() - 1, {});
  CHECK_FALSE(o.vehicles.empty());
  CHECK_FALSE(o.trails.empty());
  const fs::path out = fs::temp_directory_path() / "interplay_test_render" / "episode.png";
  fs::create_directories(out.parent_path());
  app::render_scenario(*sc, o, out);
  CHECK(fs::file_size(out) > 5000);
}

TEST_CASE("render: the subtitle follows a long title instead of running into it") {
  // Figure 6's titles are longer than the 200 px the subtitle used to start at.
  auto sc = std::make_shared<const sim::Scenario>(sim::load_scenario(fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "intersection.yaml"));
  const fs::path dir = fs::temp_directory_path() / "interplay_test_render";
  fs::create_directories(dir);
  app::RenderOptions o;
  o.title = "Fig. 6 intersection: a title well over two hundred pixels";
  app::render_scenario(*sc, o, dir / "title.png");
  o.subtitle = "interaction-aware; change between plans: 3: 10.3 m 2: 0.4 m";
  app::render_scenario(*sc, o, dir / "both.png");
  const test::Png title(dir / "title.png"), both(dir / "both.png");
  // The title's ink in the header band (the scale bar is at the right end).
  int right = 0;
  for (int x = 0; x < title.width() / 2; ++x)
    if (title.any_dark(x, x, 8, 30)) right = x;
  REQUIRE(right > 250);
  for (int x = 0; x <= right + 8; ++x) {
    CAPTURE(x);
    REQUIRE(both.any_dark(x, x, 8, 30) == title.any_dark(x, x, 8, 30));
  }
  bool subtitle = false;  // and the subtitle is drawn after it
  for (int x = right + 9; x < both.width() / 2 && !subtitle; ++x) subtitle = both.any_dark(x, x, 8, 30);
  CHECK(subtitle);
}

#include "eval/bench.hpp"

TEST_CASE("bench: the same table for 1 and 2 workers, and shards merge exactly") {
  app::BenchConfig cfg;
  for (const char* f : {"intersection", "merge", "overtake"})
    cfg.scenario_files.push_back((fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / (std::string(f) + ".yaml")).string());
  cfg.seeds = app::parse_seed_list("0-3,10");
  cfg.workers = 1;
  const app::BenchResult one = app::run_bench(cfg);
  cfg.workers = 2;
  const app::BenchResult two = app::run_bench(cfg);
  CHECK(app::table_markdown(one) == app::table_markdown(two));
  CHECK(app::to_json(one).dump() == app::to_json(two).dump());
  CHECK(one.episodes.size() == 15);
  // Shards 0/2 and 1/2, through JSON and back, merge into the same result.
  std::vector<app::BenchResult> parts;
  for (int i = 0; i < 2; ++i) {
    app::BenchConfig s = cfg;
    s.shard_index = i;
    s.shard_count = 2;
    parts.push_back(app::bench_from_json(app::to_json(app::run_bench(s)), "shard"));
  }
  const app::BenchResult merged = app::merge_bench(parts);
  CHECK(app::to_json(merged)["episodes"] == app::to_json(one)["episodes"]);
  CHECK(app::table_markdown(merged) == app::table_markdown(one));
  CHECK_THROWS_WITH(app::merge_bench({parts[0]}), doctest::Contains("a shard is missing"));
  CHECK_THROWS_WITH(app::merge_bench({parts[0], parts[0]}), doctest::Contains("appears in two parts"));
  CHECK_THROWS_WITH(app::parse_seed_list("0-x"), doctest::Contains("--seeds"));
  CHECK_THROWS_WITH(app::parse_shard("2/2"), doctest::Contains("--shard"));
  // The table names the method and every scenario.
  const std::string t = app::table_markdown(one);
  CHECK(t.find("w/ CVTR") != std::string::npos);
  CHECK(t.find("overtake success") != std::string::npos);
}

TEST_CASE("bench: traffic values set on the command line drive as the scenario file saying so, and are kept with the result") {
  const fs::path src = fs::path(INTERPLAY_SOURCE_DIR) / "scenarios" / "overtake.yaml";
  app::BenchConfig cfg;
  cfg.scenario_files = {src.string()};
  cfg.seeds = {0, 1, 2};
  cfg.workers = 1;
  const app::BenchResult plain = app::run_bench(cfg);
  cfg.traffic_sets = {"traffic.driver.idm.time_headway_s=1.5"};
  const app::BenchResult set = app::run_bench(cfg);
  // A copy of the file with the value in its traffic section (the column's own driver section
  // keeps only its min gap, so the default reaches it).
  std::ifstream in(src);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string anchor = "traffic:\n";
  REQUIRE(text.find(anchor) != std::string::npos);
  text.insert(text.find(anchor) + anchor.size(), "  driver: {idm: {time_headway_s: 1.5}}\n");
  const fs::path copy = fs::temp_directory_path() / "interplay-test-bench-traffic-sets.yaml";
  std::ofstream(copy) << text;
  app::BenchConfig file_cfg = cfg;
  file_cfg.scenario_files = {copy.string()};
  file_cfg.traffic_sets.clear();
  const app::BenchResult file = app::run_bench(file_cfg);
  fs::remove(copy);
  REQUIRE(set.episodes.size() == 3);
  bool differs = false;
  for (std::size_t k = 0; k < 3; ++k) {
    CHECK(set.episodes[k].log_hash == file.episodes[k].log_hash);
    differs = differs || set.episodes[k].log_hash != plain.episodes[k].log_hash;
  }
  CHECK(differs);  // the value reached the traffic
  // Kept through bench.json; shards merge only with the same values.
  const app::BenchResult back = app::bench_from_json(app::to_json(set), "set");
  CHECK(back.config.traffic_sets == cfg.traffic_sets);
  std::vector<app::BenchResult> parts;
  for (int i = 0; i < 2; ++i) {
    app::BenchConfig s = cfg;
    s.shard_index = i;
    s.shard_count = 2;
    if (i == 1) s.traffic_sets.clear();
    parts.push_back(app::bench_from_json(app::to_json(app::run_bench(s)), "shard"));
  }
  CHECK_THROWS_WITH(app::merge_bench(parts), doctest::Contains("different benchmark configuration"));
  nlohmann::json bad = app::to_json(set);
  bad["config"]["traffic_sets"] = {"replan_every=3"};
  CHECK_THROWS_WITH(app::bench_from_json(bad, "bad.json"), doctest::Contains("bad.json: config.traffic_sets: expected traffic.KEY=VALUE"));
}
