#pragma once
// Line plots (training curves) as SVG or PNG through cairo: axes with ticks, one line per series,
// a legend; or scatters (markers). Enough for the paper's Figure 5 and the evaluation's figure, not
// a plotting library.

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace interplay::app {

struct Series {
  std::string label;
  std::vector<double> x, y;
  std::array<double, 3> rgb{0.2, 0.2, 0.2};
  bool markers = false;  ///< a scatter: a small dot per point, no line
  /// A band drawn translucent under the line (the spread across training seeds): lo[i]..hi[i] at
  /// x[i]; empty: none.
  std::vector<double> lo, hi;
};

struct PlotOptions {
  std::string title, x_label, y_label;
  double y_min = 0.0, y_max = 1.0;  ///< y_min == y_max: from the data
  bool log_y = false;               ///< a logarithmic y axis (errors that fall by orders of magnitude); points <= 0 are left out
  int width_px = 640, height_px = 400;
};

/// Writes the plot to `out` (.svg or .png); throws std::runtime_error naming the file.
void plot_lines(const std::vector<Series>& series, const PlotOptions& options, const std::filesystem::path& out);

/// A distinct colour per index (a fixed palette).
std::array<double, 3> palette(std::size_t index);

}  // namespace interplay::app
