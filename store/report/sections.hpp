// The report's sections, one per figure of the reference paper. Each reads its views (already filtered by
// campaign), and either makes its plots or says why not (view missing from the store, or empty for the
// campaign).
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "store/report/plot_spec.hpp"
#include "store/report/report_db.hpp"

namespace dpiflow::store::report {

struct Section {
  std::string id;
  std::string title;
  std::vector<std::string> views;  // the views it reads
  std::string status = "ok";       // ok | missing | empty | partial
  std::vector<std::string> notes;  // what is missing, fits, counts
  std::vector<Plot> plots;
};

struct SectionContext {
  std::string campaign;
  std::map<std::string, ViewData> views;  // every view of the store, filtered by the campaign
  Gnuplot* gnuplot = nullptr;
  ReportDb* db = nullptr;
  const ViewData& view(const std::string& name) const;
};

std::vector<Section> build_sections(SectionContext& ctx);

// Model expression of the surface stage ("a + b*v + c*theta + d*v^2 + e*theta^2") as a gnuplot expression in
// VV (m/s), TT (deg) and DD (um), with the coefficients' values inlined; "" if it cannot be translated (a
// variable without a known column, or an unknown coefficient). Integer literals become reals (gnuplot divides
// integers as integers), except exponents.
std::string model_to_gnuplot(const std::string& model, const std::map<std::string, double>& coefficients,
                             const std::map<std::string, std::string>& variable_columns, std::string* why);

}  // namespace dpiflow::store::report
