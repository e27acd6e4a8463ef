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
  // The points: each combination of these columns' values (e.g. velocity_m_s, angle_deg) is compared on its
  // own, against its own reference group. Empty = all rows are one point.
  std::vector<std::string> group;
  // The reference group of each point: the one whose knob value equals this (a string), or for a number the
  // nearest within 1% of it. Unset = the point's first group (the smallest value: for a step or a
  // tolerance, the most accurate).
  std::optional<Json> reference;
};

// From rows holding the columns of `spec` (others are ignored): one row per point and knob value, ordered by
// the point, then by the knob's value (numbers ascending, then strings), with the columns
//   the group columns, BY, n, reference (1 for the point's reference group),
//   per response R: mean_R, sd_R (sample standard deviation over the group, 0 for one row),
//                   delta_R (mean_R - the reference's), z_R (delta_R / its standard error
//                   sqrt(sd^2/n + sd_ref^2/n_ref); null where that is 0),
//   per cost C: median_C, ratio_C (median_C / the reference's; null if that is 0).
// Null cells are left out of a column's statistics (a group with none has null statistics); a statistic
// that is not finite (an infinite input) is null. QueryError for a
// missing column, a non-numeric response or cost value, a row without a knob or group value, or a reference
// that matches no group of some point (the point is named).
Table tradeoff_table(const Table& rows, const TradeoffSpec& spec);

}  // namespace dpiflow::store
