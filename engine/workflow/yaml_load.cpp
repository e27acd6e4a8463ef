#include "engine/workflow/yaml_load.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_map>
#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "engine/core/diagnostic.hpp"

namespace dpiflow::wf {
namespace {

[[noreturn]] void fail(const std::string& file, int line, int column, const std::string& msg) {
  Diagnostic d;
  d.file = file;
  d.line = line;
  d.column = column;
  d.message = msg;
  throw InputError({d});
}

// Length of the UTF-8 sequence starting at s[i], or 0 if it is not valid UTF-8.
std::size_t utf8_length(const std::string& s, std::size_t i) {
  const auto b = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = b(i);
  std::size_t n = 0;
  unsigned lo = 0x80, hi = 0xBF;
  if (c < 0x80) return 1;
  if (c >= 0xC2 && c <= 0xDF)
    n = 2;
  else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;
    if (c == 0xED) hi = 0x9F;
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;
    if (c == 0xF4) hi = 0x8F;
  } else
    return 0;
  if (i + n > s.size()) return 0;
  for (std::size_t k = 1; k < n; ++k) {
    const unsigned x = b(i + k);
    if (x < (k == 1 ? lo : 0x80) || x > (k == 1 ? hi : 0xBF)) return 0;
  }
  return n;
}

// Refuses binary input: the first NUL byte or invalid UTF-8 sequence, by byte offset, line and column.
void check_text(const std::string& text, const std::string& file) {
  int line = 1, column = 1;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = text[i] == '\0' ? 0 : utf8_length(text, i);
    if (n == 0) {
      const bool nul = text[i] == '\0';
      fail(file, line, column,
           "not a text YAML file: " + std::string(nul ? "a NUL byte" : "a byte that is not UTF-8 text") +
               " at byte offset " + std::to_string(i) + " (a workflow or scene is UTF-8 text)");
    }
    if (text[i] == '\n') {
      ++line;
      column = 0;
    }
    ++column;
    i += n;
  }
}

// Counts the nodes of the first document as if every alias were expanded, without expanding anything: an
// anchored node's expanded size is remembered and an alias adds it.
class Counter : public YAML::EventHandler {
 public:
  Counter(std::string file, std::size_t max_nodes, int max_depth)
      : file_(std::move(file)), max_nodes_(max_nodes), max_depth_(max_depth) {}
  std::size_t total() const { return total_; }

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& m, YAML::anchor_t a) override { leaf(m, a); }
  void OnScalar(const YAML::Mark& m, const std::string&, YAML::anchor_t a, const std::string&) override {
    leaf(m, a);
  }
  void OnAnchor(const YAML::Mark&, const std::string& name) override { pending_name_ = name; }
  void OnAlias(const YAML::Mark& m, YAML::anchor_t a) override {
    for (const auto& f : stack_)
      if (f.anchor == a) recursive(m, a);
    auto it = sizes_.find(a);
    add(m, it == sizes_.end() ? 1 : it->second, true);
  }
  void OnSequenceStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                       YAML::EmitterStyle::value) override {
    open(m, a);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark& m, const std::string&, YAML::anchor_t a,
                  YAML::EmitterStyle::value) override {
    open(m, a);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Frame {
    YAML::anchor_t anchor;
    std::size_t start;
  };
  std::string file_;
  std::size_t max_nodes_;
  int max_depth_;
  std::size_t total_ = 0;
  std::vector<Frame> stack_;
  std::unordered_map<YAML::anchor_t, std::size_t> sizes_;
  std::unordered_map<YAML::anchor_t, std::string> names_;
  std::string pending_name_;  // from OnAnchor, for the next node

  void name(YAML::anchor_t a) {
    if (a) names_[a] = pending_name_;
    pending_name_.clear();
  }
  // An alias inside the node it names would make the tree infinite (yaml-cpp builds a cycle).
  [[noreturn]] void recursive(const YAML::Mark& m, YAML::anchor_t a) {
    const std::string& n = names_[a];
    fail(file_, m.line + 1, m.column + 1,
         "recursive alias" + (n.empty() ? std::string() : " '*" + n + "'") +
             ": it names a list or mapping that contains it");
  }

  void add(const YAML::Mark& m, std::size_t n, bool alias) {
    total_ += n;
    if (total_ <= max_nodes_) return;
    fail(file_, m.line + 1, m.column + 1,
         "the document has more than " + std::to_string(max_nodes_) + " nodes once its aliases are expanded" +
             (alias ? " (this alias brings " + std::to_string(n) + "; an alias bomb?)" : ""));
  }
  void leaf(const YAML::Mark& m, YAML::anchor_t a) {
    name(a);
    add(m, 1, false);
    if (a) sizes_[a] = 1;
  }
  void open(const YAML::Mark& m, YAML::anchor_t a) {
    name(a);
    if (static_cast<int>(stack_.size()) >= max_depth_)
      fail(file_, m.line + 1, m.column + 1,
           "nesting too deep: more than " + std::to_string(max_depth_) +
               " lists or mappings inside one another");
    add(m, 1, false);
    stack_.push_back({a, total_ - 1});
  }
  void close() {
    if (stack_.empty()) return;
    const Frame f = stack_.back();
    stack_.pop_back();
    if (f.anchor) sizes_[f.anchor] = total_ - f.start;
  }
};

// A second document in the file would be ignored silently by YAML::Load: refuse it where it starts.
class SecondDocument : public YAML::EventHandler {
 public:
  explicit SecondDocument(std::string file) : file_(std::move(file)) {}
  void OnDocumentStart(const YAML::Mark& m) override {
    fail(file_, m.line + 1, m.column + 1,
         "a second YAML document starts here (after `---`): a workflow or scene file holds one document");
  }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {
  }
  void OnMapEnd() override {}

 private:
  std::string file_;
};

// The line `line` (1-based) of `text` is indented with a tab: the usual cause of yaml-cpp's "illegal map
// value" and friends.
bool tab_indented(const std::string& text, int line) {
  std::size_t at = 0;
  for (int l = 1; l < line && at != std::string::npos; ++l) {
    at = text.find('\n', at);
    if (at != std::string::npos) ++at;
  }
  for (; at != std::string::npos && at < text.size() && (text[at] == ' ' || text[at] == '\t'); ++at)
    if (text[at] == '\t') return true;
  return false;
}

[[noreturn]] void malformed(const YAML::Exception& e, const std::string& file, const std::string& text) {
  const int line = e.mark.line >= 0 ? e.mark.line + 1 : 0;
  std::string msg = "malformed YAML: " + e.msg;
  if (line > 0 && tab_indented(text, line))
    msg += " (this line is indented with a tab: YAML indents with spaces)";
  fail(file, line, e.mark.column >= 0 ? e.mark.column + 1 : 0, msg);
}

}  // namespace

std::size_t expanded_yaml_nodes(const std::string& text, const std::string& file, std::size_t max_nodes,
                                int max_depth) {
  std::istringstream in(text);
  Counter c(file, max_nodes, max_depth);
  try {
    YAML::Parser parser(in);
    parser.HandleNextDocument(c);
    SecondDocument second(file);
    parser.HandleNextDocument(second);
  } catch (const YAML::Exception& e) {
    malformed(e, file, text);
  }
  return c.total();
}

YAML::Node load_yaml_text(const std::string& text, const std::string& file) {
  check_text(text, file);
  expanded_yaml_nodes(text, file);
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    malformed(e, file, text);
  }
}

YAML::Node load_yaml_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, 0, 0, "cannot read the file: " + std::string(std::strerror(errno)));
  std::ostringstream ss;
  ss << in.rdbuf();
  return load_yaml_text(ss.str(), path);
}

}  // namespace dpiflow::wf
