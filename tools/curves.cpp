#include "tools/curves.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "tools/renderer.hpp"

namespace safehands {

namespace {

struct Canvas {
  Image img;
  Canvas(int w, int h) {
    img.width = w, img.height = h;
    img.rgb.assign(size_t(w) * h * 3, 255);
  }
  void dot(int x, int y, const unsigned char c[3]) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    for (int k = 0; k < 3; ++k) img.rgb[(size_t(y) * img.width + x) * 3 + k] = c[k];
  }
  void line(double x0, double y0, double x1, double y1, const unsigned char c[3], int thick = 2) {
    const int n = std::max(1, int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))));
    for (int i = 0; i <= n; ++i) {
      const double t = double(i) / n;
      for (int dx = 0; dx < thick; ++dx)
        for (int dy = 0; dy < thick; ++dy) dot(int(x0 + t * (x1 - x0)) + dx, int(y0 + t * (y1 - y0)) + dy, c);
    }
  }
};

// A 3 x 5 pixel font for axis numbers: digits, '-', '.', 'e', '+', 'k', 'M' (rows top to bottom,
// 3 bits each, most significant bit left).
const unsigned char* glyph(char ch) {
  static const unsigned char digits[10][5] = {{7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7},
                                              {5, 5, 7, 1, 1}, {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1},
                                              {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7}};
  static const unsigned char minus[5] = {0, 0, 7, 0, 0}, dot[5] = {0, 0, 0, 0, 2}, e[5] = {0, 7, 7, 4, 7},
                             plus[5] = {0, 2, 7, 2, 0}, k[5] = {4, 5, 6, 5, 5}, big_m[5] = {5, 7, 7, 5, 5},
                             space[5] = {0, 0, 0, 0, 0};
  if (ch >= '0' && ch <= '9') return digits[ch - '0'];
  switch (ch) {
    case '-': return minus;
    case '.': return dot;
    case 'e': return e;
    case '+': return plus;
    case 'k': return k;
    case 'M': return big_m;
    default: return space;
  }
}

void text(Canvas& cv, int x, int y, const std::string& s, int scale = 2) {
  const unsigned char ink[3] = {60, 60, 60};
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char* g = glyph(s[i]);
    for (int row = 0; row < 5; ++row)
      for (int col = 0; col < 3; ++col)
        if (g[row] & (4 >> col))
          for (int dy = 0; dy < scale; ++dy)
            for (int dx = 0; dx < scale; ++dx) cv.dot(x + int(i) * 4 * scale + col * scale + dx, y + row * scale + dy, ink);
  }
}

std::string number(double v) {
  char buf[32];
  if (std::abs(v) >= 1e6) std::snprintf(buf, sizeof buf, "%.3gM", v / 1e6);
  else if (std::abs(v) >= 1e4) std::snprintf(buf, sizeof buf, "%.3gk", v / 1e3);
  else std::snprintf(buf, sizeof buf, "%.3g", v);
  return buf;
}

// One panel: axes box, the series, and a horizontal reference line if `ref` is finite; the
// y range at the left edge and the last env-step count under the right end.
void panel(Canvas& cv, int left, int top, int w, int h, const std::vector<double>& x,
           const std::vector<std::vector<double>>& ys, const std::vector<const unsigned char*>& colors, double ref) {
  const unsigned char black[3] = {40, 40, 40}, grey[3] = {200, 200, 200}, red[3] = {220, 60, 60};
  double lo = ref, hi = ref;
  if (!std::isfinite(ref)) lo = 1e300, hi = -1e300;
  for (const auto& y : ys)
    for (double v : y) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(hi > lo)) hi = lo + 1;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  const double x0 = x.empty() ? 0 : x.front(), x1 = x.empty() || x.back() <= x0 ? x0 + 1 : x.back();
  auto px = [&](double v) { return left + (v - x0) / (x1 - x0) * w; };
  auto py = [&](double v) { return top + h - (v - lo) / (hi - lo) * h; };
  for (int k = 1; k < 4; ++k) cv.line(left, top + k * h / 4.0, left + w, top + k * h / 4.0, grey, 1);
  cv.line(left, top, left + w, top, black, 1);
  cv.line(left, top + h, left + w, top + h, black, 1);
  cv.line(left, top, left, top + h, black, 1);
  cv.line(left + w, top, left + w, top + h, black, 1);
  if (std::isfinite(ref)) cv.line(left, py(ref), left + w, py(ref), red, 1);
  for (size_t s = 0; s < ys.size(); ++s)
    for (size_t i = 1; i < ys[s].size(); ++i) cv.line(px(x[i - 1]), py(ys[s][i - 1]), px(x[i]), py(ys[s][i]), colors[s]);
  text(cv, left + 4, top + 4, number(hi));
  text(cv, left + 4, top + h - 14, number(lo));
  text(cv, left + w - 60, top + h + 8, number(x1));
  text(cv, left, top + h + 8, number(x0));
}

}  // namespace

void write_curves_png(const std::string& path, const std::vector<CurvePoint>& points, double cost_limit) {
  Canvas cv(1000, 400);
  std::vector<double> x, ret, c0, c1;
  for (const CurvePoint& p : points) {
    x.push_back(p.env_steps);
    ret.push_back(p.ep_ret);
    c0.push_back(p.ep_cost[0]);
    c1.push_back(p.ep_cost[1]);
  }
  const unsigned char blue[3] = {40, 90, 200}, orange[3] = {230, 130, 30}, green[3] = {40, 160, 80};
  panel(cv, 40, 30, 430, 330, x, {ret}, {blue}, NAN);                       // return
  panel(cv, 530, 30, 430, 330, x, {c0, c1}, {orange, green}, cost_limit);   // costs and the limit
  write_png(path, cv.img);
}

}  // namespace safehands
