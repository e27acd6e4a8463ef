#include "engine/core/json_path.hpp"

#include <string>

namespace dpiflow {

const Json* json_at(const Json& doc, std::string_view dotted) {
  const Json* cur = &doc;
  while (true) {
    if (!cur->is_object()) return nullptr;
    auto whole = cur->find(std::string(dotted));
    if (whole != cur->end()) return &*whole;
    const auto dot = dotted.find('.');
    if (dot == std::string_view::npos) return nullptr;
    auto head = cur->find(std::string(dotted.substr(0, dot)));
    if (head == cur->end()) return nullptr;
    cur = &*head;
    dotted.remove_prefix(dot + 1);
  }
}

std::optional<double> number_at(const Json& doc, std::string_view dotted) {
  const Json* v = json_at(doc, dotted);
  if (!v || !v->is_number()) return std::nullopt;
  return v->get<double>();
}

double number_at(const Json& doc, std::string_view dotted, double fallback) {
  return number_at(doc, dotted).value_or(fallback);
}

}  // namespace dpiflow
