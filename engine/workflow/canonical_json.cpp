#include "engine/workflow/canonical_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/core/units.hpp"
#include "engine/workflow.hpp"

namespace dpiflow::wf {

namespace {
void append_string(const std::string& s, std::string& out) {
  out += '"';
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '"')
      out += "\\\"";
    else if (c == '\\')
      out += "\\\\";
    else if (c < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out += ch;
    }
  }
  out += '"';
}
}  // namespace

void append_canonical(const Json& j, std::string& out) {
  switch (j.type()) {
    case Json::value_t::null:
      out += "null";
      break;
    case Json::value_t::boolean:
      out += j.get<bool>() ? "true" : "false";
      break;
    case Json::value_t::number_integer:
      out += std::to_string(j.get<std::int64_t>());
      break;
    case Json::value_t::number_unsigned:
      out += std::to_string(j.get<std::uint64_t>());
      break;
    case Json::value_t::number_float: {
      const double v = canonical_double(j.get<double>());
      if (!std::isfinite(v)) throw std::invalid_argument("non-finite number in a canonical document");
      char buf[40];  // "%.15g" (to_chars with general format and precision 15 is specified as printf's %.15g)
      auto res = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 15);
      out.append(buf, res.ptr);
      break;
    }
    case Json::value_t::string:
      append_string(j.get_ref<const std::string&>(), out);
      break;
    case Json::value_t::array: {
      out += '[';
      bool first = true;
      for (const auto& v : j) {
        if (!first) out += ',';
        first = false;
        append_canonical(v, out);
      }
      out += ']';
      break;
    }
    case Json::value_t::object: {  // std::map: iteration is in sorted key order
      out += '{';
      bool first = true;
      for (auto it = j.begin(); it != j.end(); ++it) {
        if (!first) out += ',';
        first = false;
        append_string(it.key(), out);
        out += ':';
        append_canonical(it.value(), out);
      }
      out += '}';
      break;
    }
    case Json::value_t::binary:
    case Json::value_t::discarded:
      throw std::invalid_argument("unsupported value in a canonical document");
  }
}

std::string canonical_json(const Json& j) {
  std::string out;
  append_canonical(j, out);
  return out;
}

void canonicalize_numbers(Json& j) {
  if (j.is_number_float()) {
    j = canonical_double(j.get<double>());
  } else if (j.is_structured()) {
    for (auto& v : j) canonicalize_numbers(v);
  }
}

}  // namespace dpiflow::wf

namespace dpiflow {

std::string task_key(const std::string& stage, const std::string& version, const Json& params,
                     const std::vector<std::string>& upstream) {
  // {"params":...,"stage":"...","upstream":[...],"version":"..."}: the canonical text of that object.
  std::string text;
  text.reserve(256);
  text += "{\"params\":";
  wf::append_canonical(params, text);
  text += ",\"stage\":";
  wf::append_canonical(Json(stage), text);
  text += ",\"upstream\":[";
  for (std::size_t i = 0; i < upstream.size(); ++i) {
    if (i) text += ',';
    text += '"';
    text += upstream[i];
    text += '"';
  }
  text += "],\"version\":";
  wf::append_canonical(Json(version), text);
  text += '}';
  return sha256_hex(text);
}

}  // namespace dpiflow
