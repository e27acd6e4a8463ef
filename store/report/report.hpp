// `dpiflow report`: a folder with the campaign's views as CSV tables, summary.md and one self-contained
// report.html (plots inlined as SVG, rendered by gnuplot) showing what the reference paper's figures show.
// Reads the store through its own read-only connection; a section whose views are missing or empty says so.
#pragma once
#include <string>
#include <vector>

#include "store/report/report_error.hpp"

namespace dpiflow::store::report {

struct ReportOptions {
  std::string store_path;
  std::string campaign;
  std::string out_dir;
  std::string gnuplot = "gnuplot";  // program used to render the plots
  bool plots = true;                // false: tables and summary only
};

struct TableFile {
  std::string view;
  std::string path;
  std::size_t rows = 0;
};

struct SectionStatus {
  std::string title;
  std::string status;  // ok | missing | empty | partial
  std::size_t plots = 0, rendered = 0;
};

struct ReportResult {
  std::string out_dir, html_path, summary_path;
  std::vector<TableFile> tables;
  std::vector<SectionStatus> sections;
  std::vector<std::string> warnings;  // gnuplot missing, plots that failed
  std::string fpf_table;              // the dispersion view as a Markdown table ("" if none)
};

// Throws ReportError (no store, not a dpiflow store, unknown campaign with the known ones, unwritable
// folder).
ReportResult generate_report(const ReportOptions& options);

}  // namespace dpiflow::store::report
