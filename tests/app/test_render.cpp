#include <doctest/doctest.h>

#include <filesystem>
#include <fstream>

#include "interplay/sim/scenario.hpp"
#include "render.hpp"
#include "summary.hpp"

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
