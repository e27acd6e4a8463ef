// A plot described as data (series, labels, extra gnuplot lines) and rendered through Gnuplot to SVG.
#pragma once
#include <string>
#include <utility>
#include <vector>

#include "store/report/gnuplot.hpp"

namespace dpiflow::store::report {

struct Series {
  Series(std::string t, Block r, std::string s = "lines", std::string u = "")
      : title(std::move(t)), rows(std::move(r)), style(std::move(s)), using_cols(std::move(u)) {}
  std::string title;
  Block rows;                   // columns as the style needs: x y | x y ylow yhigh
  std::string style = "lines";  // gnuplot `with` clause: lines, points, linespoints, steps, yerrorlines, ...
  std::string using_cols;       // gnuplot `using` clause; "" = 1:2 (1:2:3:4 for error styles)
};

struct PlotSpec {
  std::string title;  // first line: what; the caption carries campaign, units and counts
  std::string xlabel, ylabel;
  bool logx = false;
  std::string setup;             // extra gnuplot commands before `plot` (ranges, functions)
  std::string command = "plot";  // or "splot" (maps: the functions come first, the data series after them)
  std::vector<Series> series;
  std::vector<std::string> functions;  // further plot terms, e.g. "f1(x) with lines title 'fit'"
  int width = 760, height = 460;
};

struct Plot {
  std::string title;
  std::string caption;  // campaign, units, sample counts
  std::string svg;      // "" if not rendered
  std::string error;    // why not rendered
};

Plot render(Gnuplot& gp, const PlotSpec& spec, const std::string& caption);

}  // namespace dpiflow::store::report
