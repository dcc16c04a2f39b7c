// Reading a written PNG back, pixel by pixel, for tests of what pictures show.
#pragma once

#include <cairo.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <memory>

#include <doctest/doctest.h>

namespace interplay::test {

struct Png {
  std::unique_ptr<cairo_surface_t, decltype(&cairo_surface_destroy)> s{nullptr, &cairo_surface_destroy};
  explicit Png(const std::filesystem::path& f) : s(cairo_image_surface_create_from_png(f.c_str()), &cairo_surface_destroy) {
    REQUIRE(cairo_surface_status(s.get()) == CAIRO_STATUS_SUCCESS);
  }
  int width() const { return cairo_image_surface_get_width(s.get()); }
  // Whether the pixel is drawn in roughly this colour (ARGB32, premultiplied; opaque here).
  bool near(int x, int y, std::array<double, 3> rgb) const {
    const unsigned char* p = cairo_image_surface_get_data(s.get()) + y * cairo_image_surface_get_stride(s.get()) + 4 * x;
    return std::abs(p[2] - 255.0 * rgb[0]) < 40 && std::abs(p[1] - 255.0 * rgb[1]) < 40 && std::abs(p[0] - 255.0 * rgb[2]) < 40;
  }
  bool any_near(int x0, int x1, int y0, int y1, std::array<double, 3> rgb) const {
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (near(x, y, rgb)) return true;
    return false;
  }
  bool any_dark(int x0, int x1, int y0, int y1) const { return any_near(x0, x1, y0, y1, {0.2, 0.2, 0.2}); }
};

}  // namespace interplay::test
