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
