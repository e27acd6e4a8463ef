// `dpiflow report CAMPAIGN --store PATH --out DIR` (or -w WORKFLOW.yaml): the campaign's views as CSV tables,
// summary.md and a self-contained report.html with the paper's figures (docs/report.md).
#include <filesystem>
#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "store/query.hpp"
#include "store/report/report.hpp"

namespace dpiflow::cli {
namespace {

struct ReportCliOptions {
  std::string campaign;
  std::string out;
  std::string gnuplot = "gnuplot";
  bool no_plots = false;
};

CommandRegistrar reg("report", 60, [](CLI::App& app, AppContext& ctx) {
  auto* sub = app.add_subcommand("report", "Write a campaign's tables, summary.md and report.html (plots)");
  auto o = std::make_shared<ReportCliOptions>();
  auto store = add_store_option(sub);
  sub->add_option("campaign", o->campaign, "campaign name (default with -w: the workflow's campaign)");
  sub->add_option("-o,--out", o->out, "output folder (default: report-CAMPAIGN)");
  sub->add_option("--gnuplot", o->gnuplot, "gnuplot program used to render the plots")->capture_default_str();
  sub->add_flag("--no-plots", o->no_plots, "tables and summary only");
  sub->footer("Example: dpiflow report quickstart -w workflows/quickstart.yaml --out out/quickstart-report");
  return std::function<int()>([o, store, &ctx]() {
    return run_store_command([&]() {
      store::report::ReportOptions ro;
      ro.store_path = resolve_store_path(*store);
      { store::Reader check(ro.store_path); }  // the checks of every read-only open (exit codes 2 and 4)
      ro.campaign = o->campaign;
      if (ro.campaign.empty()) {
        if (store->workflow.empty()) {
          std::cerr << "dpiflow: error: report: give CAMPAIGN (or -w WORKFLOW.yaml to take its campaign)\n";
          return int(kBadInput);
        }
        ro.campaign = workflow_campaign(store->workflow);
      }
      ro.out_dir = o->out.empty() ? "report-" + ro.campaign : o->out;
      ro.gnuplot = o->gnuplot;
      ro.plots = !o->no_plots;
      store::report::ReportResult res;
      try {
        res = store::report::generate_report(ro);
      } catch (const store::report::ReportError& e) {
        std::cerr << "dpiflow: error: report: " << e.what() << "\n";
        return int(kBadInput);
      }
      for (const auto& w : res.warnings) std::cerr << "dpiflow: warning: report: " << w << "\n";
      if (!ctx.quiet) {
        if (res.fpf_table.empty())
          std::cout << "No dispersion results for campaign " << ro.campaign << ".\n";
        else
          std::cout << "FPF table, campaign " << ro.campaign << " (fractions of the loaded drug):\n\n"
                    << res.fpf_table << "\n";
        for (const auto& s : res.sections)
          if (s.status != "ok") std::cout << "section '" << s.title << "': " << s.status << "\n";
      }
      std::cout << "report: " << res.html_path << "\nsummary: " << res.summary_path
                << "\ntables: " << (std::filesystem::path(res.out_dir) / "tables").string() << " ("
                << res.tables.size() << " CSV files)\n";
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
