#include "view/render.hpp"

#include "view/cairo_out.hpp"
#include "interplay/sim/files.hpp"
#include "core/output.hpp"

#include <cairo-svg.h>
#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <memory>
#include <stdexcept>

namespace interplay::app {

namespace {

using sim::Vec2;

struct Rgba {
  double r, g, b, a = 1.0;
};
constexpr Rgba kBackground{0.95, 0.95, 0.93};
constexpr Rgba kAsphalt{0.36, 0.36, 0.38};
constexpr Rgba kConnector{0.42, 0.42, 0.45};
constexpr Rgba kMarking{1.0, 1.0, 1.0};
constexpr Rgba kCentre{1.0, 1.0, 1.0, 0.25};
constexpr Rgba kConnectorCentre{0.55, 0.75, 1.0, 0.8};
constexpr Rgba kConflict{1.0, 0.45, 0.1, 0.55};
constexpr Rgba kEgo{0.85, 0.1, 0.1};
constexpr Rgba kTraffic{1.0, 0.6, 0.1};
constexpr Rgba kText{0.1, 0.1, 0.1};

// World (x east, y north) to picture (x right, y down).
struct View {
  sim::Aabb world;
  double k = 8.0;
  double margin = 40.0;
  double header = 36.0;
  double width() const { return (world.max.x - world.min.x) * k + 2 * margin; }
  double height() const { return (world.max.y - world.min.y) * k + 2 * margin + header; }
  Vec2 px(Vec2 p) const { return {(p.x - world.min.x) * k + margin, (world.max.y - p.y) * k + margin + header}; }
};

class Painter {
 public:
  Painter(cairo_t* cr, const View& view) : cr_(cr), v_(view) {}

  void colour(const Rgba& c) { cairo_set_source_rgba(cr_, c.r, c.g, c.b, c.a); }
  void path(const std::vector<Vec2>& pts, bool close = false) {
    cairo_new_path(cr_);
    for (std::size_t i = 0; i < pts.size(); ++i) {
      const Vec2 q = v_.px(pts[i]);
      if (i == 0) cairo_move_to(cr_, q.x, q.y);
      else cairo_line_to(cr_, q.x, q.y);
    }
    if (close) cairo_close_path(cr_);
  }
  void fill(const std::vector<Vec2>& pts, const Rgba& c) {
    path(pts, true);
    colour(c);
    cairo_fill(cr_);
  }
  void stroke(const std::vector<Vec2>& pts, const Rgba& c, double width_px, double dash_px = 0.0) {
    path(pts);
    colour(c);
    cairo_set_line_width(cr_, width_px);
    if (dash_px > 0) {
      const double d[2] = {dash_px, dash_px};
      cairo_set_dash(cr_, d, 2, 0);
    }
    cairo_stroke(cr_);
    cairo_set_dash(cr_, nullptr, 0, 0);
  }
  void circle(Vec2 c, double r_m, const Rgba& fill_c, const Rgba& line_c) {
    const Vec2 q = v_.px(c);
    cairo_new_path(cr_);
    cairo_arc(cr_, q.x, q.y, r_m * v_.k, 0, 2 * M_PI);
    colour(fill_c);
    cairo_fill_preserve(cr_);
    colour(line_c);
    cairo_set_line_width(cr_, 1.5);
    cairo_stroke(cr_);
  }
  /// Draws `s` with its baseline's start at `at_px`; returns the advance (pixels) so that text can follow it.
  double text(Vec2 at_px, const std::string& s, double size, const Rgba& c, bool bold = false) {
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    colour(c);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, s.c_str(), &ext);
    cairo_move_to(cr_, at_px.x, at_px.y);
    cairo_show_text(cr_, s.c_str());
    return ext.x_advance;
  }
  void label(Vec2 world, const std::string& s, double size, const Rgba& c) {
    const Vec2 q = v_.px(world);
    // A light halo keeps labels readable over asphalt.
    cairo_select_font_face(cr_, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr_, size);
    cairo_text_extents_t ext;
    cairo_text_extents(cr_, s.c_str(), &ext);
    cairo_new_path(cr_);
    cairo_rectangle(cr_, q.x - 2, q.y - ext.height - 2, ext.x_advance + 4, ext.height + 5);
    colour({1, 1, 1, 0.75});
    cairo_fill(cr_);
    text(q, s, size, c);
  }
  const View& view() const { return v_; }
  cairo_t* cr() { return cr_; }

 private:
  cairo_t* cr_;
  const View& v_;
};

}  // namespace

std::vector<Vec2> lane_offset_line(const sim::Lane& lane, double d, double s0, double s1, double overlap_m) {
  std::vector<Vec2> pts;
  const auto& c = lane.centre;
  pts.push_back(c.position(s0 - overlap_m, d, true));
  for (std::size_t i = 1; i + 1 < c.points().size(); ++i) {
    const double s = c.s_at_vertex(i);
    if (s > s0 && s < s1) pts.push_back(c.position(s, d));
  }
  pts.push_back(c.position(s1 + overlap_m, d, true));
  return pts;
}

namespace {

std::vector<Vec2> edge(const sim::Lane& lane, double d, double s0, double s1, double overlap_m = 0.0) {
  return lane_offset_line(lane, d, s0, s1, overlap_m);
}

std::vector<Vec2> strip(const sim::Lane& lane, double s0, double s1, double half, double overlap_m = 0.0) {
  auto left = edge(lane, half, s0, s1, overlap_m);
  auto right = edge(lane, -half, s0, s1, overlap_m);
  left.insert(left.end(), right.rbegin(), right.rend());
  return left;
}

std::vector<Vec2> box(const sim::Pose2& p, double length, double width) {
  const Vec2 f = sim::unit_from_heading(p.heading_rad), l = sim::left_normal(f);
  const Vec2 c = p.position;
  return {c + f * (0.5 * length) + l * (0.5 * width), c - f * (0.5 * length) + l * (0.5 * width),
          c - f * (0.5 * length) - l * (0.5 * width), c + f * (0.5 * length) - l * (0.5 * width)};
}

void draw_arrow(Painter& p, const sim::Lane& lane, double s, const Rgba& c) {
  const sim::Pose2 pose = lane.centre.pose(s);
  const Vec2 f = sim::unit_from_heading(pose.heading_rad), l = sim::left_normal(f);
  const Vec2 tip = pose.position + f * 1.2;
  p.fill({tip, pose.position - f * 0.8 + l * 0.7, pose.position - f * 0.4, pose.position - f * 0.8 - l * 0.7}, c);
}

void draw(Painter& p, const sim::Scenario& sc, const RenderOptions& o) {
  const sim::LaneGraph& g = sc.graph;
  const View& v = p.view();
  cairo_set_line_join(p.cr(), CAIRO_LINE_JOIN_ROUND);
  cairo_set_line_cap(p.cr(), CAIRO_LINE_CAP_BUTT);
  p.colour(kBackground);
  cairo_paint(p.cr());

  // Asphalt: roads first, connectors on top.
  for (const sim::Lane& l : g.lanes())
    if (!l.is_connector()) p.fill(strip(l, 0, l.length_m(), 0.5 * l.width_m + 0.02, 0.05), kAsphalt);
  for (const sim::Lane& l : g.lanes())
    if (l.is_connector()) p.fill(strip(l, 0, l.length_m(), 0.5 * l.width_m, 0.02), kConnector);

  // Markings: outer edges solid, boundaries between same-direction lanes dashed (solid where lane
  // changes are not allowed).
  const double mark_px = std::max(1.0, 0.12 * v.k);
  for (const sim::Lane& l : g.lanes()) {
    if (l.is_connector()) continue;
    const double half = 0.5 * l.width_m;
    if (l.right == sim::kNoLane) p.stroke(edge(l, -half, 0, l.length_m()), kMarking, mark_px);
    else p.stroke(edge(l, -half, 0, l.length_m()), kMarking, mark_px, l.change_right_allowed ? 3 * v.k : 0);
    if (l.left == sim::kNoLane) p.stroke(edge(l, half, 0, l.length_m()), kMarking, mark_px);
    p.stroke(edge(l, 0, 0, l.length_m()), kCentre, 1.0, 0.6 * v.k);
    for (double s = 8.0; s < l.length_m() - 4.0; s += 25.0) draw_arrow(p, l, s, {1, 1, 1, 0.55});
  }
  for (const sim::Lane& l : g.lanes())
    if (l.is_connector()) p.stroke(l.centre.points(), kConnectorCentre, 1.2, 0.4 * v.k);

  if (o.conflict_zones) {
    for (const sim::Conflict& c : g.conflicts()) {
      for (auto [id, s0, s1] : {std::tuple{c.lane_a, c.a_begin_m, c.a_end_m}, std::tuple{c.lane_b, c.b_begin_m, c.b_end_m}}) {
        const sim::Lane& l = g.lane(id);
        if (s1 - s0 < 0.05) continue;
        p.stroke(edge(l, 0.0, s0, s1), {kConflict.r, kConflict.g, kConflict.b, 0.35}, std::max(2.0, 0.35 * v.k));
      }
    }
  }

  if (o.lane_names) {
    for (const sim::Lane& l : g.lanes())
      if (!l.is_connector()) p.label(l.centre.position(std::min(12.0, 0.5 * l.length_m())), l.name, 11, kText);
  }

  // Flow entries.
  if (o.flows) {
    for (const sim::FlowSpec& f : sc.traffic.flows) {
      const sim::Lane& l = g.lane(f.route.front());
      draw_arrow(p, l, 1.5, kTraffic);
    }
  }

  // Ego route, start and goal.
  const double start_s = g.project_on_lane(sc.ego.start_lane, sc.ego.start.position).s_m;
  const double goal_s = g.project_on_lane(sc.ego.goal_lane, sc.ego.goal).s_m;
  const std::vector<Vec2> route = g.route_centre_line(sc.ego.route, start_s, goal_s);
  if (route.size() > 1) p.stroke(route, {kEgo.r, kEgo.g, kEgo.b, 0.45}, std::max(1.5, 0.25 * v.k), 0.8 * v.k);
  p.circle(sc.ego.goal, sc.ego.goal_radius_m, {kEgo.r, kEgo.g, kEgo.b, 0.25}, kEgo);
  p.label(sc.ego.goal + Vec2{sc.ego.goal_radius_m + 0.5, -0.5}, "goal", 12, kEgo);

  for (const Trail& t : o.trails)
    p.stroke(t.points, t.is_ego ? Rgba{kEgo.r, kEgo.g, kEgo.b, 0.7} : Rgba{kTraffic.r, kTraffic.g, kTraffic.b, 0.55},
             std::max(1.0, 0.15 * v.k));
  for (const auto& c : o.candidates)
    if (c.size() > 1) p.stroke(c, {0.35, 0.35, 0.35, 0.55}, 1.0);
  for (const auto& f : o.predictions)
    if (f.size() > 1) p.stroke(f, kTraffic, std::max(1.5, 0.25 * v.k), 0.5 * v.k);
  if (o.plan.size() > 1) p.stroke(o.plan, kEgo, std::max(1.5, 0.3 * v.k));

  std::vector<VehicleDraw> vehicles = o.vehicles;
  if (std::none_of(vehicles.begin(), vehicles.end(), [](const VehicleDraw& d) { return d.is_ego; }))
    vehicles.push_back({sc.ego.start, sc.ego.length_m, sc.ego.width_m, true});
  for (const VehicleDraw& d : vehicles) {
    const auto b = box(d.pose, d.length_m, d.width_m);
    p.fill(b, d.is_ego ? kEgo : kTraffic);
    p.path(b, true);
    p.colour({0.1, 0.1, 0.1});
    cairo_set_line_width(p.cr(), 1.0);
    cairo_stroke(p.cr());
    const Vec2 f = sim::unit_from_heading(d.pose.heading_rad), l = sim::left_normal(f);
    const Vec2 front = d.pose.position + f * (0.5 * d.length_m);
    p.fill({front, front - f * 0.9 + l * (0.3 * d.width_m), front - f * 0.9 - l * (0.3 * d.width_m)}, {1, 1, 1, 0.8});
  }
  for (const VehicleDraw& d : vehicles)
    if (d.is_ego) p.label(d.pose.position + Vec2{2.0, 2.0}, "ego", 12, kEgo);

  // Header and scale bar.
  // The subtitle follows the title (a fixed offset ran long titles, Figure 6's, into it).
  const double title_px = p.text({v.margin, 26}, o.title.empty() ? sc.name : o.title, 18, kText, true);
  if (!o.subtitle.empty()) p.text({v.margin + std::max(200.0, title_px + 16.0), 26}, o.subtitle, 13, kText);
  const double bar_m = v.k > 12 ? 10.0 : 20.0;
  const double x0 = v.width() - v.margin - bar_m * v.k, y0 = 24;
  cairo_new_path(p.cr());
  cairo_move_to(p.cr(), x0, y0);
  cairo_line_to(p.cr(), x0 + bar_m * v.k, y0);
  p.colour(kText);
  cairo_set_line_width(p.cr(), 2.0);
  cairo_stroke(p.cr());
  p.text({x0, y0 - 5}, std::to_string(static_cast<int>(bar_m)) + " m", 11, kText);
}

struct SurfaceDeleter {
  void operator()(cairo_surface_t* s) const { cairo_surface_destroy(s); }
};
struct ContextDeleter {
  void operator()(cairo_t* c) const { cairo_destroy(c); }
};

}  // namespace

void render_scenario(const sim::Scenario& sc, const RenderOptions& o, const std::filesystem::path& out) {
  View v;
  v.world = sc.graph.bounds().inflated(3.0);
  v.world.expand(sc.ego.goal);
  for (const VehicleDraw& d : o.vehicles) v.world.expand(d.pose.position);
  const double span = std::max(v.world.max.x - v.world.min.x, v.world.max.y - v.world.min.y);
  v.k = o.pixels_per_m > 0 ? o.pixels_per_m : std::clamp(1400.0 / span, 3.0, 20.0);

  const std::string ext = out.extension().string();
  // The picture's folder is made first, as the -o folders are (`run -o out --render out/a.png`
  // works), so that a path that cannot be written fails before anything is drawn.
  if (out.has_parent_path()) sim::make_folder(out.parent_path());
  std::string bytes;  // outlives the surface, which streams into it
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface;
  if (ext == ".svg") {
    surface.reset(cairo_svg_surface_create_for_stream(append_to_string, &bytes, v.width(), v.height()));
  } else if (ext == ".png") {
    surface.reset(cairo_image_surface_create(CAIRO_FORMAT_ARGB32, static_cast<int>(std::ceil(v.width())),
                                             static_cast<int>(std::ceil(v.height()))));
  } else {
    throw std::runtime_error(out.string() + ": unknown picture format \"" + ext + "\": expected .svg or .png");
  }
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(out.string() + ": cannot create the picture: " +
                             cairo_status_to_string(cairo_surface_status(surface.get())));
  {
    std::unique_ptr<cairo_t, ContextDeleter> cr(cairo_create(surface.get()));
    Painter painter(cr.get(), v);
    draw(painter, sc, o);
  }
  cairo_surface_flush(surface.get());
  if (ext == ".png") {
    const cairo_status_t st = cairo_surface_write_to_png_stream(surface.get(), append_to_string, &bytes);
    if (st != CAIRO_STATUS_SUCCESS)
      throw std::runtime_error(out.string() + ": cannot encode the PNG: " + cairo_status_to_string(st));
  }
  cairo_surface_finish(surface.get());
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(out.string() + ": cannot draw the picture: " +
                             cairo_status_to_string(cairo_surface_status(surface.get())));
  write_file(out.string(), bytes);
}

}  // namespace interplay::app
