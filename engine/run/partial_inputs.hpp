// Partial results: a fan-in task that ran with some inputs failed (min_inputs), and every task downstream of
// such a result, computed from other inputs than its key names. The scheduler records which upstream results
// such a task was given (store::AttemptInfo::inputs), reuses the result only while the same inputs are all
// that can be had, and recomputes it once the missing ones exist (docs/canonical-form.md, "Partial results").
#pragma once
#include <string>
#include <unordered_map>
#include <vector>

#include "store/store.hpp"

namespace dpiflow::run {

// The inputs record of a task given the results `ids` of those of its `upstream` keys that it can use:
// "" when every upstream key has a complete result there, else {"of": N, "used": ["KEY@ATTEMPT", ...]} in
// upstream order.
std::string partial_inputs(const std::vector<std::string>& upstream,
                           const std::unordered_map<std::string, store::ResultIdentity>& ids);

// For messages: "computed from 11 of 12 inputs, the others failed or have no result", or "computed from its 2
// inputs, one or more of them partial".
std::string describe_partial(const std::string& inputs);

}  // namespace dpiflow::run
