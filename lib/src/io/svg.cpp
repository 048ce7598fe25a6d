#include "hstool/io/svg.hpp"

#include <cstdio>

namespace hstool {

Svg::Svg(double width, double height) {
  const std::string w = num(width), h = num(height);
  s_ = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + w + "\" height=\"" + h + "\" viewBox=\"0 0 " + w + " " + h +
       "\" font-family=\"sans-serif\" font-size=\"12\">\n";
  s_ += "<rect width=\"" + w + "\" height=\"" + h + "\" fill=\"white\"/>\n";
}

std::string Svg::fix(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.2f", v);
  return b;
}

std::string Svg::num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

Svg& Svg::raw(const std::string& element) {
  s_ += element;
  return *this;
}

Svg& Svg::text(double x, double y, const std::string& content, const std::string& attrs) {
  s_ += "<text x=\"" + fix(x) + "\" y=\"" + fix(y) + "\"" + (attrs.empty() ? "" : " " + attrs) + ">" + content + "</text>\n";
  return *this;
}

Svg& Svg::line(double x1, double y1, double x2, double y2, const std::string& attrs) {
  s_ += "<line x1=\"" + fix(x1) + "\" y1=\"" + fix(y1) + "\" x2=\"" + fix(x2) + "\" y2=\"" + fix(y2) + "\" " + attrs + "/>\n";
  return *this;
}

Svg& Svg::polyline(const std::vector<std::pair<double, double>>& pts, const std::string& stroke) {
  s_ += "<polyline fill=\"none\" stroke=\"" + stroke + "\" stroke-width=\"1.5\" points=\"";
  for (const auto& [x, y] : pts) s_ += fix(x) + "," + fix(y) + " ";
  s_ += "\"/>\n";
  return *this;
}

Svg& Svg::circle(double cx, double cy, double r, const std::string& stroke) {
  s_ += "<circle cx=\"" + fix(cx) + "\" cy=\"" + fix(cy) + "\" r=\"" + num(r) + "\" fill=\"none\" stroke=\"" + stroke +
        "\" stroke-width=\"2\"/>\n";
  return *this;
}

std::string Svg::str() const { return s_ + "</svg>\n"; }

void SvgChart::axes(Svg& svg, const std::string& xtitle, const std::string& ytitle, bool grid) const {
  svg.line(L, H - B, W - R, H - B, "stroke=\"black\"");
  svg.line(L, T, L, H - B, "stroke=\"black\"");
  for (int i = 0; i <= 5; ++i) {
    const double xv = xmax * i / 5, yv = ymax * i / 5;
    svg.text(X(xv), H - B + 18, Svg::num(xv), "text-anchor=\"middle\"");
    svg.text(L - 6, Y(yv) + 4, Svg::num(yv), "text-anchor=\"end\"");
    if (grid) svg.line(L, Y(yv), W - R, Y(yv), "stroke=\"#ddd\"");
  }
  svg.text((L + W - R) / 2, H - 12, xtitle, "text-anchor=\"middle\"");
  const std::string mid = Svg::fix((T + H - B) / 2);
  svg.raw("<text x=\"18\" y=\"" + mid + "\" text-anchor=\"middle\" transform=\"rotate(-90 18 " + mid + ")\">" + ytitle + "</text>\n");
}

}  // namespace hstool
