// `dpiflow tradeoff VIEW --by KNOB --responses ... [--cost ...]`: accuracy against cost from a view
// (store/tradeoff.hpp): per value of a fidelity knob, the responses' mean and scatter over the replicates,
// the median cost, and both against a reference value of the knob.
#include <algorithm>
#include <iostream>

#include "engine/cli/commands.hpp"
#include "engine/cli/store_option.hpp"
#include "store/query.hpp"
#include "store/tradeoff.hpp"

namespace dpiflow::cli {
namespace {

struct TradeoffOptions {
  std::string view, by, reference, campaign, format = "table";
  std::vector<std::string> group, responses, costs = {"cpu_s"}, where;
  bool all_campaigns = false;
};

// "2.1e-9" -> a number, anything else -> a string
Json reference_value(const std::string& s) {
  std::size_t used = 0;
  try {
    const double x = std::stod(s, &used);
    if (used == s.size()) return Json(x);
  } catch (const std::exception&) {
  }
  return Json(s);
}

CommandRegistrar reg("tradeoff", 55, [](CLI::App& app, AppContext&) {
  auto* sub = app.add_subcommand(
      "tradeoff", "Accuracy against cost: a view's responses and cost per value of a fidelity knob");
  auto o = std::make_shared<TradeoffOptions>();
  auto store = add_store_option(sub);
  sub->add_option("view", o->view, "view name (e.g. impact)")->required();
  sub->add_option("--by", o->by, "the knob: the column whose values are compared (e.g. dt_s)")->required();
  sub->add_option(
         "--group", o->group,
         "columns whose values make the points (e.g. velocity_m_s,angle_deg): each point is compared "
         "on its own, against its own reference; comma-separated")
      ->delimiter(',');
  sub->add_option("--responses", o->responses, "numeric columns to compare, comma-separated")
      ->delimiter(',')
      ->required();
  sub->add_option("--cost", o->costs, "numeric cost columns (their medians), comma-separated")
      ->delimiter(',')
      ->capture_default_str();
  sub->add_option("--reference", o->reference,
                  "the knob value the others are compared with (a number matches the nearest group within "
                  "1%; default: the smallest value)");
  sub->add_option("--where", o->where, "COLUMN OP VALUE, as in `query`; repeat to AND");
  add_campaign_options(sub, o->campaign, o->all_campaigns);
  sub->add_option("--format", o->format, "table, csv or json")->capture_default_str();
  sub->footer(
      "Per point (--group) and knob value: n rows; per response R mean_R, sd_R (sample standard deviation "
      "over the group), delta_R (against the reference group) and z_R (delta_R over its standard error: |z| "
      "below ~2 is within the replicates' scatter); per cost C median_C and ratio_C (against the "
      "reference).\n"
      "Example: dpiflow tradeoff impact -w workflows/impact-timestep.yaml --group velocity_m_s,angle_deg "
      "--by dt_s --responses fpf_loaded,rpf_loaded,dpf_loaded --cost cpu_s,steps");
  return std::function<int()>([o, store]() {
    return run_store_command([&]() {
      const auto fmt = store::parse_format(o->format);
      store::Reader reader(resolve_store_path(*store));
      store::ViewQuery q;
      q.view = o->view;
      q.where = o->where;
      q.columns = {o->by};
      for (const auto* list : {&o->group, &o->responses, &o->costs})
        for (const auto& c : *list)
          if (std::find(q.columns.begin(), q.columns.end(), c) == q.columns.end()) q.columns.push_back(c);
      q.campaign = scoped_campaign(*store, o->campaign, o->all_campaigns);
      store::TradeoffSpec spec;
      spec.by = o->by;
      spec.group = o->group;
      spec.responses = o->responses;
      spec.costs = o->costs;
      if (!o->reference.empty()) spec.reference = reference_value(o->reference);
      store::write_table(store::tradeoff_table(reader.query(q), spec), fmt, std::cout);
      return int(kOk);
    });
  });
});

}  // namespace
}  // namespace dpiflow::cli
