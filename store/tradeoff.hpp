// Accuracy against cost from a view: the rows grouped by the value of one column (a fidelity knob: the time
// step, the drug count, the stiffness profile, ...), and per group the mean and the scatter of the responses
// over the group's replicates, the median cost, and both against a reference group. The spread between the
// groups against the scatter within them says whether the knob moves the result; the cost ratio says what it
// costs. No physics here: any view, any numeric columns.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "store/query.hpp"

namespace dpiflow::store {

struct TradeoffSpec {
  std::string by;                      // the knob: rows are grouped by its value
  std::vector<std::string> responses;  // numeric columns whose mean and scatter are compared
  std::vector<std::string> costs;      // numeric columns whose median is compared (e.g. cpu_s, steps)
  // The reference group: the one whose value equals this (a string), or for a number the nearest group
  // within 1% of it. Unset = the first group (the smallest value: for a step or a tolerance, the most
  // accurate).
  std::optional<Json> reference;
};

// From rows holding the columns of `spec` (others are ignored): one row per group, ordered by the knob's
// value (numbers ascending, then strings), with the columns
//   BY, n, reference (1 for the reference group),
//   per response R: mean_R, sd_R (sample standard deviation over the group, 0 for one row),
//                   delta_R (mean_R - the reference's), z_R (delta_R / its standard error
//                   sqrt(sd^2/n + sd_ref^2/n_ref); null where that is 0),
//   per cost C: median_C, ratio_C (median_C / the reference's; null if that is 0).
// Null cells are left out of a column's statistics (a group with none has null statistics). QueryError for a
// missing column, a non-numeric response or cost value, a null knob value, or a reference that matches no
// group.
Table tradeoff_table(const Table& rows, const TradeoffSpec& spec);

}  // namespace dpiflow::store
