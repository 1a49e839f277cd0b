#include "tools/curves.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <string>

namespace safehands {

namespace {

using Color = unsigned char[3];
const Color kInk = {50, 50, 50}, kGrid = {215, 215, 215}, kLimit = {220, 50, 50};
const Color kReturn = {40, 90, 200}, kHand0 = {230, 130, 30}, kHand1 = {40, 160, 80};

struct Canvas {
  Image img;
  Canvas(int w, int h) {
    img.width = w, img.height = h;
    img.rgb.assign(size_t(w) * h * 3, 255);
  }
  void dot(int x, int y, const Color c) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    for (int k = 0; k < 3; ++k) img.rgb[(size_t(y) * img.width + x) * 3 + k] = c[k];
  }
  void line(double x0, double y0, double x1, double y1, const Color c, int thick = 2) {
    const int n = std::max(1, int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))));
    for (int i = 0; i <= n; ++i) {
      const double t = double(i) / n;
      for (int dx = 0; dx < thick; ++dx)
        for (int dy = 0; dy < thick; ++dy) dot(int(x0 + t * (x1 - x0)) + dx, int(y0 + t * (y1 - y0)) + dy, c);
    }
  }
};

// A 5 x 7 pixel font: digits, capitals (text is drawn upper-cased) and the punctuation the
// labels use; rows top to bottom, 5 bits each, most significant bit left.
const unsigned char* glyph(char ch) {
  static const unsigned char digits[10][7] = {
      {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}, {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E},
      {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}, {0x1F, 0x02, 0x04, 0x02, 0x01, 0x11, 0x0E},
      {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}, {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E},
      {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08},
      {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}, {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}};
  static const unsigned char letters[26][7] = {
      {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}, {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E},
      {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}, {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C},
      {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}, {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10},
      {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}, {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11},
      {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}, {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C},
      {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}, {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F},
      {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}, {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11},
      {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10},
      {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}, {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11},
      {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}, {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04},
      {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}, {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04},
      {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}, {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11},
      {0x11, 0x11, 0x11, 0x0A, 0x04, 0x04, 0x04}, {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}};
  static const unsigned char minus[7] = {0, 0, 0, 0x1F, 0, 0, 0}, dot[7] = {0, 0, 0, 0, 0, 0x0C, 0x0C},
                             plus[7] = {0, 0x04, 0x04, 0x1F, 0x04, 0x04, 0}, equals[7] = {0, 0, 0x1F, 0, 0x1F, 0, 0},
                             open[7] = {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02},
                             close[7] = {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08},
                             colon[7] = {0, 0x0C, 0x0C, 0, 0x0C, 0x0C, 0}, comma[7] = {0, 0, 0, 0, 0x0C, 0x04, 0x08},
                             space[7] = {0, 0, 0, 0, 0, 0, 0};
  const char c = char(std::toupper(static_cast<unsigned char>(ch)));
  if (c >= '0' && c <= '9') return digits[c - '0'];
  if (c >= 'A' && c <= 'Z') return letters[c - 'A'];
  switch (c) {
    case '-': return minus;
    case '.': return dot;
    case '+': return plus;
    case '=': return equals;
    case '(': return open;
    case ')': return close;
    case ':': return colon;
    case ',': return comma;
    default: return space;
  }
}

constexpr int kScale = 2, kAdvance = 6 * kScale, kTextHeight = 7 * kScale;
int text_width(const std::string& s) { return int(s.size()) * kAdvance - kScale; }

void text(Canvas& cv, int x, int y, const std::string& s, const Color c = kInk) {
  for (size_t i = 0; i < s.size(); ++i) {
    const unsigned char* g = glyph(s[i]);
    for (int row = 0; row < 7; ++row)
      for (int col = 0; col < 5; ++col)
        if (g[row] & (0x10 >> col))
          for (int dy = 0; dy < kScale; ++dy)
            for (int dx = 0; dx < kScale; ++dx) cv.dot(x + int(i) * kAdvance + col * kScale + dx, y + row * kScale + dy, c);
  }
}

// Round tick values across [lo, hi]: a step of 1, 2 or 5 times a power of ten, about five ticks.
std::vector<double> ticks(double lo, double hi, double& step) {
  const double raw = (hi - lo) / 5, mag = std::pow(10.0, std::floor(std::log10(raw))), norm = raw / mag;
  step = (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  std::vector<double> out;
  for (double t = std::ceil(lo / step) * step; t <= hi + 1e-9 * step; t += step) out.push_back(std::abs(t) < 1e-12 * step ? 0 : t);
  return out;
}

// One format for all the ticks of an axis: one unit (K or M from the largest tick) and as
// many decimals as the step needs in it.
std::vector<std::string> tick_labels(const std::vector<double>& ticks, double step) {
  double largest = step;
  for (double t : ticks) largest = std::max(largest, std::abs(t));
  const double unit = largest >= 1e6 ? 1e6 : largest >= 1e4 ? 1e3 : 1;
  const double s = step / unit;
  const int decimals = s >= 1 ? 0 : int(std::ceil(-std::log10(s) - 1e-9));
  std::vector<std::string> out;
  for (double t : ticks) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.*f%s", decimals, t / unit, unit == 1e6 ? "M" : unit == 1e3 ? "K" : "");
    out.push_back(buf);
  }
  return out;
}

struct Series {
  std::vector<double> y;
  const unsigned char* color;
  std::string label;
};

// One panel: title, box, grid and y ticks at round values, env-step ticks and axis title,
// the series, a horizontal limit line if `limit` is finite, a legend.
void panel(Canvas& cv, int left, int top, int w, int h, const std::string& title, const std::vector<double>& x,
           const std::vector<Series>& series, double limit, const std::string& limit_label) {
  text(cv, left + (w - text_width(title)) / 2, top - kTextHeight - 10, title);
  cv.line(left, top, left + w, top, kInk, 1);
  cv.line(left, top + h, left + w, top + h, kInk, 1);
  cv.line(left, top, left, top + h, kInk, 1);
  cv.line(left + w, top, left + w, top + h, kInk, 1);
  const std::string x_title = "ENV-STEPS";
  text(cv, left + (w - text_width(x_title)) / 2, top + h + 12 + kTextHeight + 8, x_title);
  if (x.empty()) {
    const std::string none = "NO FINISHED EPISODES YET";
    text(cv, left + (w - text_width(none)) / 2, top + (h - kTextHeight) / 2, none);
    return;
  }
  double lo = std::isfinite(limit) ? limit : 1e300, hi = std::isfinite(limit) ? limit : -1e300;
  for (const Series& s : series)
    for (double v : s.y) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(hi > lo)) lo -= 0.5, hi += 0.5;
  const double pad = 0.05 * (hi - lo);
  lo -= pad, hi += pad;
  const double x0 = x.front(), x1 = x.back() > x0 ? x.back() : x0 + 1;
  auto px = [&](double v) { return left + (v - x0) / (x1 - x0) * w; };
  auto py = [&](double v) { return top + h - (v - lo) / (hi - lo) * h; };
  double step;
  const std::vector<double> y_ticks = ticks(lo, hi, step);
  const std::vector<std::string> y_labels = tick_labels(y_ticks, step);
  for (size_t i = 0; i < y_ticks.size(); ++i) {
    const double y = py(y_ticks[i]);
    cv.line(left + 1, y, left + w - 1, y, kGrid, 1);
    cv.line(left - 5, y, left, y, kInk, 1);
    text(cv, left - 9 - text_width(y_labels[i]), int(y) - kTextHeight / 2, y_labels[i]);
  }
  const std::vector<double> x_ticks = ticks(x0, x1, step);
  const std::vector<std::string> x_labels = tick_labels(x_ticks, step);
  for (size_t i = 0; i < x_ticks.size(); ++i) {
    const double xx = px(x_ticks[i]);
    cv.line(xx, top + h, xx, top + h + 5, kInk, 1);
    text(cv, int(xx) - text_width(x_labels[i]) / 2, top + h + 10, x_labels[i]);
  }
  if (std::isfinite(limit)) cv.line(left + 1, py(limit), left + w - 1, py(limit), kLimit, 1);
  for (const Series& s : series)
    for (size_t i = 1; i < s.y.size(); ++i) cv.line(px(x[i - 1]), py(s.y[i - 1]), px(x[i]), py(s.y[i]), s.color);
  // legend, in one row under the axis title, clear of the data
  int lx = left;
  const int ly = top + h + 12 + 2 * kTextHeight + 20;
  auto entry = [&](const unsigned char* color, const std::string& label) {
    for (int k = 0; k < 3; ++k) cv.line(lx, ly + kTextHeight / 2 + k - 1, lx + 22, ly + kTextHeight / 2 + k - 1, color, 1);
    text(cv, lx + 28, ly, label);
    lx += 28 + text_width(label) + 30;
  };
  for (const Series& s : series)
    if (!s.label.empty()) entry(s.color, s.label);
  if (std::isfinite(limit)) entry(kLimit, limit_label);
}

}  // namespace

Image render_curves(const std::vector<CurvePoint>& points, double cost_limit) {
  Canvas cv(1100, 470);
  std::vector<double> x, ret, c0, c1;
  for (const CurvePoint& p : points) {
    x.push_back(p.env_steps);
    ret.push_back(p.ep_ret);
    c0.push_back(p.ep_cost[0]);
    c1.push_back(p.ep_cost[1]);
  }
  char limit[64];
  std::snprintf(limit, sizeof limit, "COST LIMIT %g", cost_limit);
  panel(cv, 90, 40, 430, 330, "EPISODE RETURN", x, {{ret, kReturn, ""}}, NAN, "");
  panel(cv, 640, 40, 430, 330, "EPISODE COST PER HAND", x, {{c0, kHand0, "HAND 0"}, {c1, kHand1, "HAND 1"}}, cost_limit, limit);
  return cv.img;
}

void write_curves_png(const std::string& path, const std::vector<CurvePoint>& points, double cost_limit) {
  write_png(path, render_curves(points, cost_limit));
}

}  // namespace safehands
