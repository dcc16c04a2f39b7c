// Figure 5's line plots: what the pictures must show, read back pixel by pixel.
#include <doctest/doctest.h>

#include <cairo.h>

#include <cmath>
#include <filesystem>
#include <memory>

#include "view/plot.hpp"
#include "png.hpp"

namespace fs = std::filesystem;
using namespace interplay::app;

using interplay::test::Png;

TEST_CASE("plot: a log y axis draws 10^x straight, skips points <= 0, and the y label is drawn") {
  const fs::path dir = fs::temp_directory_path() / "interplay_test_plot";
  fs::create_directories(dir);
  Series s{"error", {}, {}, {0.84, 0.15, 0.16}, false, {}, {}};
  for (int i = 0; i <= 100; ++i) {
    s.x.push_back(i);
    s.y.push_back(i == 50 ? 0.0 : std::pow(10.0, i / 50.0 - 1.0));  // 0.1 .. 10, one zero
  }
  PlotOptions o{"t", "x", "metres", 0.0, 0.0, true, 640, 400};
  const fs::path f = dir / "log.png";
  plot_lines({s}, o, f);
  Png png(f);
  // The frame: left 64, right 624, top 32, bottom 352; 10^x on a log axis is the frame's diagonal.
  const auto line_at = [&](double x) {  // pixel of the series at data x, on the straight line
    return std::pair<int, int>{static_cast<int>(64 + x / 100.0 * 560), static_cast<int>(352 - x / 100.0 * 320)};
  };
  for (double x : {10.0, 25.0, 75.0, 90.0}) {
    const auto [px, py] = line_at(x);
    CHECK_MESSAGE(png.any_near(px - 2, px + 2, py - 2, py + 2, s.rgb), "x = " << x);
  }
  // The zero is left out: no line dives to the bottom of the frame under x = 50.
  const auto [mx, my] = line_at(50.0);
  CHECK_FALSE(png.any_near(mx - 1, mx + 1, my + 20, 350, s.rgb));
  // The rotated y label sits in the left margin, centred on the frame's height.
  CHECK(png.any_dark(4, 28, 160, 224));
}

TEST_CASE("plot: a linear axis maps the given range onto the frame") {
  const fs::path dir = fs::temp_directory_path() / "interplay_test_plot";
  fs::create_directories(dir);
  Series s{"success", {0.0, 100.0}, {0.25, 0.75}, {0.12, 0.47, 0.71}, false, {}, {}};
  const fs::path f = dir / "lin.png";
  plot_lines({s}, {"t", "episodes", "success rate", 0.0, 1.0, false, 640, 400}, f);
  Png png(f);
  CHECK(png.any_near(64 + 280 - 2, 64 + 280 + 2, 192 - 2, 192 + 2, s.rgb));  // the midpoint (50, 0.5)
  CHECK(png.any_dark(4, 28, 160, 224));
}

TEST_CASE("plot: a band (the spread across training seeds) is drawn translucent under its line") {
  const fs::path dir = fs::temp_directory_path() / "interplay_test_plot";
  fs::create_directories(dir);
  Series s{"success", {0.0, 100.0}, {0.5, 0.5}, {0.12, 0.47, 0.71}, false, {0.25, 0.25}, {0.75, 0.75}};
  const fs::path f = dir / "band.png";
  plot_lines({s}, {"t", "episodes", "success rate", 0.0, 1.0, false, 640, 400}, f);
  Png png(f);
  // Inside the band, away from the line (y = 0.6 -> pixel 160): the colour at 18 % over white.
  const std::array<double, 3> tint{1 - 0.18 * (1 - 0.12), 1 - 0.18 * (1 - 0.47), 1 - 0.18 * (1 - 0.71)};
  CHECK(png.near(344, 160, tint));
  CHECK_FALSE(png.near(344, 100, tint));  // above the band (y = 0.79): white
  CHECK(png.any_near(342, 346, 190, 194, s.rgb));  // the line over it
}
