// curves.png: both panels carry their series, the cost limit line and legend; a run without
// finished episodes gets panels that say so instead of empty axes.
#include <gtest/gtest.h>

#include <cmath>

#include "tools/curves.hpp"

namespace safehands {
namespace {

int count_color(const Image& img, int x0, int x1, int y0, int y1, unsigned char r, unsigned char g, unsigned char b) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) {
      const unsigned char* p = img.rgb.data() + (size_t(y) * img.width + x) * 3;
      n += p[0] == r && p[1] == g && p[2] == b;
    }
  return n;
}

TEST(Curves, SeriesLimitAndLegendAreDrawn) {
  std::vector<CurvePoint> points;
  for (int i = 0; i < 200; ++i) points.push_back({2048.0 * (i + 1), std::sin(0.05 * i), {40.0 - 0.2 * i, 10.0 + 0.1 * i}});
  const Image img = render_curves(points, 25);
  const int half = img.width / 2;
  EXPECT_GT(count_color(img, 0, half, 0, img.height, 40, 90, 200), 300) << "the return";
  EXPECT_EQ(count_color(img, half, img.width, 0, img.height, 40, 90, 200), 0) << "the return only on the left";
  EXPECT_GT(count_color(img, half, img.width, 0, img.height, 230, 130, 30), 300) << "hand 0's cost";
  EXPECT_GT(count_color(img, half, img.width, 0, img.height, 40, 160, 80), 300) << "hand 1's cost";
  // the limit: one horizontal red line across the cost panel (plus its legend swatch)
  int full_rows = 0;
  for (int y = 0; y < img.height; ++y) full_rows += count_color(img, half, img.width, y, y + 1, 220, 50, 50) > 300;
  EXPECT_EQ(full_rows, 1);
  EXPECT_EQ(count_color(img, 0, half, 0, img.height, 220, 50, 50), 0) << "no limit on the return panel";
}

TEST(Curves, NoFinishedEpisodesSaysSo) {
  const Image img = render_curves({}, 25);
  const unsigned char series_colors[3][3] = {{40, 90, 200}, {230, 130, 30}, {220, 50, 50}};
  for (const auto& c : series_colors) EXPECT_EQ(count_color(img, 0, img.width, 0, img.height, c[0], c[1], c[2]), 0);
  // the message: ink in the middle band of each panel
  const int mid = 40 + 330 / 2;
  EXPECT_GT(count_color(img, 90, 520, mid - 10, mid + 10, 50, 50, 50), 200);
  EXPECT_GT(count_color(img, 640, 1070, mid - 10, mid + 10, 50, 50, 50), 200);
}

}  // namespace
}  // namespace safehands
