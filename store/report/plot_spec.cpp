#include "store/report/plot_spec.hpp"

#include <sstream>

namespace dpiflow::store::report {

Plot render(Gnuplot& gp, const PlotSpec& spec, const std::string& caption) {
  Plot p;
  p.title = spec.title;
  p.caption = caption;
  std::vector<Block> blocks;
  for (const auto& s : spec.series) blocks.push_back(s.rows);
  std::ostringstream sc;
  sc << "set title " << gp_dquote(spec.title + "\n" + caption) << "\n"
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
  sc << "plot ";
  bool first = true;
  for (std::size_t i = 0; i < spec.series.size(); ++i) {
    const auto& s = spec.series[i];
    const bool err = s.style.find("error") != std::string::npos;
    sc << (first ? "" : ", \\\n     ") << gp_quote(file) << " index " << i << " using "
       << (err ? "1:2:3:4" : "1:2") << " with " << s.style << " title " << gp_quote(s.title);
    first = false;
  }
  for (const auto& f : spec.functions) {
    sc << (first ? "" : ", \\\n     ") << f;
    first = false;
  }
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
