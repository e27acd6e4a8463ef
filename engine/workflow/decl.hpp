// A workflow file's task declarations after parsing (before expansion): what `parse.cpp` hands `expand.cpp`.
#pragma once
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "engine/workflow.hpp"
#include "engine/workflow/schema.hpp"
#include "engine/workflow/sweep.hpp"
#include "engine/workflow/tree.hpp"

namespace dpiflow::wf {

struct TaskDecl {
  std::string name;
  NodeP node;                    // the task's mapping
  const Entry* entry = nullptr;  // tasks.<name> (its key's location)
  const StageSpec* spec = nullptr;
  const Schema* schema = nullptr;
  NodeP params;  // may be null
  Sweep sweep;
  std::vector<std::string> needs;
  std::vector<NodeP> needs_nodes;  // same order, for locations
  std::vector<std::string> group_by;
  NodeP group_by_node;
  std::vector<std::string> match;
  NodeP match_node;
  ExecPolicy policy;
  int min_inputs = -1;
  bool ok = true;  // false: the declaration has problems; it and its dependents are not expanded
};

struct ParsedWorkflow {
  FileP file;
  NodeP root;
  NamedSets named;
  std::vector<TaskDecl> decls;                             // file order
  std::vector<std::size_t> order;                          // topological order of decls (upstream first)
  std::map<std::string, std::unique_ptr<Schema>> schemas;  // by stage name
};

// Expands the declarations into tasks (sweeps, prerequisites, needs / group_by / match) and fills wf.tasks,
// wf.index. Problems are appended.
void expand(ParsedWorkflow& pw, const StageRegistry& registry, Workflow& wf, Problems& problems);

}  // namespace dpiflow::wf
