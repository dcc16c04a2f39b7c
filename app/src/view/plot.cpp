#include "view/plot.hpp"

#include "view/cairo_out.hpp"
#include "core/output.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <stdexcept>

namespace interplay::app {

std::array<double, 3> palette(std::size_t i) {
  static const std::array<std::array<double, 3>, 8> kColours{{{0.84, 0.15, 0.16},
                                                              {0.12, 0.47, 0.71},
                                                              {0.17, 0.63, 0.17},
                                                              {1.0, 0.5, 0.05},
                                                              {0.58, 0.4, 0.74},
                                                              {0.55, 0.34, 0.29},
                                                              {0.89, 0.47, 0.76},
                                                              {0.5, 0.5, 0.5}}};
  return kColours[i % kColours.size()];
}

namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

// 1, 2 or 5 times a power of ten, about `target` ticks over the span.
double tick_step(double span, int target) {
  const double raw = span / std::max(target, 1);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10.0 * p;
}

std::string tick_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

}  // namespace

void plot_lines(const std::vector<Series>& series, const PlotOptions& o, const std::filesystem::path& out) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = o.y_min, y1 = o.y_max;
  for (const Series& s : series)
    for (double x : s.x) {
      x0 = std::min(x0, x);
      x1 = std::max(x1, x);
    }
  const auto shown = [&](double y) { return !o.log_y || y > 0.0; };
  if (o.y_min == o.y_max) {
    y0 = std::numeric_limits<double>::infinity();
    y1 = -y0;
    for (const Series& s : series)
      for (const auto* v : {&s.y, &s.lo, &s.hi})
        for (double y : *v)
          if (shown(y)) {
            y0 = std::min(y0, y);
            y1 = std::max(y1, y);
          }
  }
  if (!std::isfinite(x0) || x1 <= x0) x0 = 0.0, x1 = std::max(x1, 1.0);
  if (o.log_y) {
    if (!std::isfinite(y0) || y0 <= 0.0) y0 = 0.1;
    if (!std::isfinite(y1) || y1 <= y0) y1 = 10.0 * y0;
  } else if (!std::isfinite(y0) || y1 <= y0) {
    y0 = 0.0, y1 = std::max(y1, y0 + 1.0);
  }
  // The y axis in plotted units (log10 of the value on a log axis).
  const auto ty = [&](double y) { return o.log_y ? std::log10(y) : y; };
  const double W = o.width_px, H = o.height_px, left = 64, right = 16, top = 32, bottom = 48;
  const auto px = [&](double x) { return left + (x - x0) / (x1 - x0) * (W - left - right); };
  const auto py = [&](double y) { return H - bottom - (ty(y) - ty(y0)) / (ty(y1) - ty(y0)) * (H - top - bottom); };
  const std::string ext = out.extension().string();
  std::string bytes;  // outlives the surface, which streams into it
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface;
  if (ext == ".svg") surface.reset(cairo_svg_surface_create_for_stream(append_to_string, &bytes, W, H));
  else if (ext == ".png") surface.reset(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, o.width_px, o.height_px));
  else throw std::runtime_error(out.string() + ": unknown picture format \"" + ext + "\": expected .svg or .png");
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) throw std::runtime_error(out.string() + ": cannot create the picture");
  std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
  cairo_t* c = cr.get();
  cairo_set_source_rgb(c, 1, 1, 1);
  cairo_paint(c);
  cairo_select_font_face(c, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, 11);
  const auto text = [&](double x, double y, const std::string& t, double align) {
    cairo_text_extents_t e;
    cairo_text_extents(c, t.c_str(), &e);
    cairo_move_to(c, x - align * e.width, y);
    cairo_show_text(c, t.c_str());
  };
  // Grid and ticks.
  cairo_set_line_width(c, 1.0);
  const double xs = tick_step(x1 - x0, 6), ys = tick_step(y1 - y0, 5);
  for (double x = std::ceil(x0 / xs) * xs; x <= x1 + 1e-9 * xs; x += xs) {
    cairo_set_source_rgb(c, 0.9, 0.9, 0.9);
    cairo_move_to(c, px(x), py(y0));
    cairo_line_to(c, px(x), py(y1));
    cairo_stroke(c);
    cairo_set_source_rgb(c, 0.2, 0.2, 0.2);
    text(px(x), H - bottom + 16, tick_text(x), 0.5);
  }
  std::vector<double> y_ticks;
  if (o.log_y) {  // 1, 2 and 5 times each power of ten in the range
    for (int d = static_cast<int>(std::floor(std::log10(y0))); d <= static_cast<int>(std::ceil(std::log10(y1))); ++d)
      for (double m : {1.0, 2.0, 5.0}) {
        const double v = m * std::pow(10.0, d);
        if (v >= y0 * (1 - 1e-9) && v <= y1 * (1 + 1e-9)) y_ticks.push_back(v);
      }
  } else {
    for (double y = std::ceil(y0 / ys) * ys; y <= y1 + 1e-9 * ys; y += ys) y_ticks.push_back(y);
  }
  for (double y : y_ticks) {
    cairo_set_source_rgb(c, 0.9, 0.9, 0.9);
    cairo_move_to(c, px(x0), py(y));
    cairo_line_to(c, px(x1), py(y));
    cairo_stroke(c);
    cairo_set_source_rgb(c, 0.2, 0.2, 0.2);
    text(left - 6, py(y) + 4, tick_text(y), 1.0);
  }
  cairo_set_source_rgb(c, 0.2, 0.2, 0.2);
  cairo_rectangle(c, left, top, W - left - right, H - top - bottom);
  cairo_stroke(c);
  text(left + 0.5 * (W - left - right), H - 10, o.x_label, 0.5);
  cairo_save(c);
  // text() places by move_to in user space, so the label's centre is the origin moved there.
  cairo_translate(c, 16, top + 0.5 * (H - top - bottom));
  cairo_rotate(c, -M_PI / 2);
  text(0, 0, o.y_label, 0.5);
  cairo_restore(c);
  cairo_set_font_size(c, 13);
  text(left + 0.5 * (W - left - right), 20, o.title, 0.5);
  cairo_set_font_size(c, 11);
  // Lines, clipped to the frame; the legend top-left inside it.
  cairo_save(c);
  cairo_rectangle(c, left, top, W - left - right, H - top - bottom);
  cairo_clip(c);
  // Bands first, so that every line is drawn over every band.
  for (const Series& s : series) {
    const std::size_t n = std::min({s.x.size(), s.lo.size(), s.hi.size()});
    if (n < 2) continue;
    std::vector<std::size_t> kept;
    for (std::size_t i = 0; i < n; ++i)
      if (shown(s.lo[i]) && shown(s.hi[i])) kept.push_back(i);
    if (kept.size() < 2) continue;
    cairo_set_source_rgba(c, s.rgb[0], s.rgb[1], s.rgb[2], 0.18);
    cairo_move_to(c, px(s.x[kept.front()]), py(s.hi[kept.front()]));
    for (std::size_t i : kept) cairo_line_to(c, px(s.x[i]), py(s.hi[i]));
    for (auto it = kept.rbegin(); it != kept.rend(); ++it) cairo_line_to(c, px(s.x[*it]), py(s.lo[*it]));
    cairo_close_path(c);
    cairo_fill(c);
  }
  cairo_set_line_width(c, 1.8);
  for (const Series& s : series) {
    cairo_set_source_rgb(c, s.rgb[0], s.rgb[1], s.rgb[2]);
    if (s.markers) {
      cairo_set_source_rgba(c, s.rgb[0], s.rgb[1], s.rgb[2], 0.45);
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
        if (!shown(s.y[i])) continue;
        cairo_new_sub_path(c);
        cairo_arc(c, px(s.x[i]), py(s.y[i]), 1.6, 0.0, 6.283185307179586);
      }
      cairo_fill(c);
      continue;
    }
    bool drawing = false;
    for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i) {
      if (!shown(s.y[i])) {
        drawing = false;
        continue;
      }
      if (!drawing) cairo_move_to(c, px(s.x[i]), py(s.y[i]));
      else cairo_line_to(c, px(s.x[i]), py(s.y[i]));
      drawing = true;
    }
    cairo_stroke(c);
  }
  cairo_restore(c);
  double ly = top + 16;
  for (const Series& s : series) {
    cairo_set_source_rgb(c, s.rgb[0], s.rgb[1], s.rgb[2]);
    cairo_set_line_width(c, 2.5);
    cairo_move_to(c, left + 10, ly - 4);
    cairo_line_to(c, left + 30, ly - 4);
    cairo_stroke(c);
    cairo_set_source_rgb(c, 0.1, 0.1, 0.1);
    text(left + 36, ly, s.label, 0.0);
    ly += 15;
  }
  cairo_surface_flush(surface.get());
  if (ext == ".png" && cairo_surface_write_to_png_stream(surface.get(), append_to_string, &bytes) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(out.string() + ": cannot encode the picture");
  cairo_surface_finish(surface.get());
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) throw std::runtime_error(out.string() + ": cannot draw the picture");
  write_file(out.string(), bytes);
}

}  // namespace interplay::app
