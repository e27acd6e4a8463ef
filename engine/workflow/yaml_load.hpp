// Loading YAML text that a user gave, with limits: a text file (no NUL byte, valid UTF-8), nesting at most
// kMaxYamlDepth deep, and at most kMaxYamlNodes nodes once every alias is expanded (a "billion laughs" alias
// bomb is refused before anything walks it). Every place that turns user YAML into a tree loads it here.
// docs/workflow.md ("Limits") documents the numbers.
#pragma once
#include <cstddef>
#include <string>

#include <yaml-cpp/yaml.h>

namespace dpiflow::wf {

// Nodes (scalars, lists, mappings, map keys included) of a document after alias expansion.
inline constexpr std::size_t kMaxYamlNodes = 1'000'000;
// Lists and mappings inside one another.
inline constexpr int kMaxYamlDepth = 200;

// The first document of `text`. Throws InputError naming `file` (and line, column) when the text is not a
// text file, is malformed YAML, or is over a limit above.
YAML::Node load_yaml_text(const std::string& text, const std::string& file);
// The same for a file; InputError also when it cannot be read.
YAML::Node load_yaml_file(const std::string& path);

// Expanded node count of the first document (throws InputError past `max_nodes` or `max_depth`); for tests.
std::size_t expanded_yaml_nodes(const std::string& text, const std::string& file,
                                std::size_t max_nodes = kMaxYamlNodes, int max_depth = kMaxYamlDepth);

}  // namespace dpiflow::wf
