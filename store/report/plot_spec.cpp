#include "store/report/plot_spec.hpp"

#include <sstream>

namespace dpiflow::store::report {
namespace {

// The caption in lines of at most `width` characters, broken after "; " (a long caption would run off both
// edges of the plot: gnuplot centres the title and does not wrap it). A longer clause stays whole.
std::string wrapped(const std::string& caption, std::size_t width = 100) {
  std::string out, line;
  std::size_t i = 0;
  while (i < caption.size()) {
    std::size_t j = caption.find(';', i);
    j = j == std::string::npos ? caption.size() : j + 1;
    const std::string piece = caption.substr(i, j - i);
    if (!line.empty() && line.size() + piece.size() > width) {
      out += line + "\n";
      const std::size_t first = piece.find_first_not_of(' ');
      line = piece.substr(first == std::string::npos ? 0 : first);
    } else {
      line += piece;
    }
    i = j;
  }
  return out + line;
}

}  // namespace

Plot render(Gnuplot& gp, const PlotSpec& spec, const std::string& caption) {
  Plot p;
  p.title = spec.title;
  p.caption = caption;
  std::vector<Block> blocks;
  for (const auto& s : spec.series) blocks.push_back(s.rows);
  std::ostringstream sc;
  sc << "set title " << gp_dquote(spec.title + "\n" + wrapped(caption)) << "\n"
     << "set xlabel " << gp_quote(spec.xlabel) << "\nset ylabel " << gp_quote(spec.ylabel) << "\n"
     << "set grid\nset key outside right top\nset samples 200\n";
  if (spec.logx) sc << "set logscale x\n";
  sc << spec.setup << "\n";
  if (spec.series.empty() && spec.functions.empty()) {
    p.error = "nothing to plot";
    return p;
  }
  std::string file;
  if (!spec.series.empty()) {
    if (gp.unavailable()) {
      p.error = *gp.unavailable();
      return p;
    }
    file = gp.data(blocks);
  }
  sc << spec.command << " ";
  bool first = true;
  auto term = [&](const std::string& t) {
    sc << (first ? "" : ", \\\n     ") << t;
    first = false;
  };
  const bool splot = spec.command == "splot";
  if (splot)
    for (const auto& f : spec.functions) term(f);
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const auto& s = spec.series[i];
    const bool err = s.style.find("error") != std::string::npos;
    const std::string cols = !s.using_cols.empty() ? s.using_cols : err ? "1:2:3:4" : "1:2";
    term(gp_quote(file) + " index " + std::to_string(i) + " using " + cols + " with " + s.style + " title " +
         gp_quote(s.title));
  }
  if (!splot)
    for (const auto& f : spec.functions) term(f);
  sc << "\n";
  std::string error;
  auto svg = gp.render(sc.str(), spec.width, spec.height, &error);
  if (svg)
    p.svg = *svg;
  else
    p.error = error;
  return p;
}

}  // namespace dpiflow::store::report
