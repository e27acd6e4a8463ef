#include "engine/run/partial_inputs.hpp"

#include "engine/core/json.hpp"

namespace dpiflow::run {

std::string partial_inputs(const std::vector<std::string>& upstream,
                           const std::unordered_map<std::string, store::ResultIdentity>& ids) {
  bool complete = true;
  Json used = Json::array();
  for (const auto& u : upstream) {
    auto it = ids.find(u);
    if (it == ids.end()) {
      complete = false;
      continue;
    }
    if (it->second.partial()) complete = false;
    used.push_back(u + "@" + std::to_string(it->second.attempt));
  }
  if (complete) return "";
  return Json{{"of", upstream.size()}, {"used", std::move(used)}}.dump();
}

std::string describe_partial(const std::string& inputs) {
  const Json j = Json::parse(inputs, nullptr, false);
  if (!j.is_object() || !j.contains("of") || !j.contains("used") || !j["used"].is_array())
    return "computed from other inputs than its key names";
  const std::size_t of = j["of"].get<std::size_t>(), used = j["used"].size();
  if (used < of)
    return "computed from " + std::to_string(used) + " of " + std::to_string(of) +
           " inputs, the others failed or have no result";
  return "computed from its " + std::to_string(of) + " inputs, one or more of them partial";
}

}  // namespace dpiflow::run
