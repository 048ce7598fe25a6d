// The one SVG writer behind every --plot (impact, cover-thickness, recovery-plan): a self-contained
// document (white background, sans-serif, no external assets), coordinates written with two decimals
// and labels with four significant digits, so plots are byte-identical across runs; and a line chart
// (axes, five ticks each way, axis titles) on top of it.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace hstool {

class Svg {
 public:
  /// The preamble: <svg width height viewBox> with a white rectangle.
  Svg(double width, double height);
  static std::string fix(double v);  ///< "%.2f": coordinates
  static std::string num(double v);  ///< "%.4g": labels
  /// Raw SVG text (an element written by the caller).
  Svg& raw(const std::string& element);
  Svg& text(double x, double y, const std::string& content, const std::string& attrs = "");
  Svg& line(double x1, double y1, double x2, double y2, const std::string& attrs);
  /// A polyline through points already in pixels.
  Svg& polyline(const std::vector<std::pair<double, double>>& pts, const std::string& stroke);
  Svg& circle(double cx, double cy, double r, const std::string& stroke);
  /// The document, closed.
  std::string str() const;

 private:
  std::string s_;
};

/// A chart: the data rectangle [0, xmax] x [0, ymax] mapped into the plot area inside the margins.
struct SvgChart {
  double W = 720, H = 420, L = 70, R = 20, T = 40, B = 55;
  double xmax = 1, ymax = 1;
  double X(double x) const { return L + (W - L - R) * x / xmax; }
  double Y(double y) const { return H - B - (H - T - B) * y / ymax; }
  /// The x and y axes, five ticks each way with their labels, gridlines when `grid`, axis titles.
  void axes(Svg& svg, const std::string& xtitle, const std::string& ytitle, bool grid) const;
};

}  // namespace hstool
