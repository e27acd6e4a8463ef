// JsonText: a JSON document held as text, whole or as its differences from a shared base text (the canonical
// parameters of a task, TaskSpec::params). In engine/core so that the store, which writes the text, needs no
// more than core.
#pragma once
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/core/json.hpp"

namespace dpiflow {

// A JSON document kept as its text (nlohmann's dump(): keys sorted, no whitespace) and parsed when needed. A
// coordinator holding 100,000 tasks keeps text instead of a JSON tree per task (a tree costs 3-5 times the
// text). The tasks of one declaration differ in a few values only, so their text can also be kept as the
// differences from a shared base text (`against`): the comma-separated segments that differ, so 100 bytes
// instead of 1,200 for an impact task. text() gives back the exact text either way; it is also what the store
// writes (task.params). Assigning a Json stores its dump().
class JsonText {
 public:
  struct Base {
    std::string text;
    std::vector<std::pair<std::uint32_t, std::uint32_t>> segments;  // (offset, length), split at every ','
  };
  JsonText() = default;
  JsonText(const Json& j) : text_(j.dump()) {}  // NOLINT(google-explicit-constructor): a drop-in for Json
  JsonText& operator=(const Json& j) {
    base_.reset();
    text_ = j.dump();
    return *this;
  }
  static std::shared_ptr<const Base> make_base(std::string text);
  // `text` as its differences from `base` (or whole, when it has another number of segments).
  static JsonText against(const std::shared_ptr<const Base>& base, const std::string& text);
  std::string text() const;  // "" = null
  std::string dump() const {
    std::string t = text();
    return t.empty() ? std::string("null") : t;
  }
  Json json() const {
    const std::string t = text();
    return t.empty() ? Json() : Json::parse(t);
  }
  operator Json() const { return json(); }  // NOLINT(google-explicit-constructor)
  // Convenience for tests and messages (each call parses): the member `key`, null if absent.
  Json operator[](const std::string& key) const {
    Json j = json();
    return j.is_object() && j.contains(key) ? Json(std::move(j[key])) : Json();
  }
  bool contains(const std::string& key) const {
    const Json j = json();
    return j.is_object() && j.contains(key);
  }
  bool is_null() const { return dump() == "null"; }
  std::size_t stored_bytes() const { return text_.capacity(); }  // for memory accounting
  friend bool operator==(const JsonText& a, const JsonText& b) { return a.dump() == b.dump(); }

 private:
  std::shared_ptr<const Base> base_;  // null: text_ is the text; else text_ holds the differing segments
  std::string text_;
};

}  // namespace dpiflow
