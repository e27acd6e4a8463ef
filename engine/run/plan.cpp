#include "engine/run/plan.hpp"

#include <algorithm>
#include <cstdio>
#include <sstream>
#include <tuple>
#include <unordered_map>

#include "engine/run/partial_inputs.hpp"
#include "engine/run/progress.hpp"

namespace dpiflow::run {
namespace {

void flatten(const Json& j, const std::string& prefix,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (j.is_object() && !j.empty()) {
    for (const auto& [k, v] : j.items()) flatten(v, prefix.empty() ? k : prefix + "." + k, out);
  } else if (j.is_array() && !j.empty()) {
    for (std::size_t i = 0; i < j.size(); ++i) flatten(j[i], prefix + "[" + std::to_string(i) + "]", out);
  } else {
    out.emplace_back(prefix, j.dump());
  }
}

using Flat = std::vector<std::pair<std::string, std::string>>;  // sorted by path

Flat flat(const Json& j) {
  Flat f;
  flatten(j, "", f);
  std::sort(f.begin(), f.end());
  return f;
}

// Paths that differ between two flattened documents (sorted merge); stops counting past `limit`.
std::vector<std::string> diff(const Flat& a, const Flat& b, std::size_t limit = SIZE_MAX) {
  std::vector<std::string> out;
  std::size_t i = 0, k = 0;
  while ((i < a.size() || k < b.size()) && out.size() <= limit) {
    if (k == b.size() || (i < a.size() && a[i].first < b[k].first)) {
      out.push_back(a[i++].first);
    } else if (i == a.size() || b[k].first < a[i].first) {
      out.push_back(b[k++].first);
    } else {
      if (a[i].second != b[k].second) out.push_back(a[i].first);
      ++i;
      ++k;
    }
  }
  return out;
}

std::string value_at(const Flat& f, const std::string& path) {
  auto it = std::lower_bound(f.begin(), f.end(), std::make_pair(path, std::string()));
  if (it == f.end() || it->first != path) return "(absent)";
  return it->second;
}

struct StageCache {
  bool loaded = false;
  std::vector<store::StoredResult> tasks;
  std::vector<Flat> flats;
  std::unordered_set<std::string> keys;  // of `tasks`
};

// Why a task that is not cached runs, from its nearest stored neighbour of the same stage: (the long reason
// for --verbose, the short one the table counts).
std::pair<std::string, std::string> neighbour_reason(const Workflow& wf, const TaskSpec& t,
                                                     const StageCache& sc, const std::vector<char>& runs) {
  const Flat mine = flat(t.params.json());
  std::size_t best = SIZE_MAX, best_d = SIZE_MAX;
  std::vector<std::string> best_paths;
  for (std::size_t s = 0; s < sc.tasks.size(); ++s) {
    auto paths = diff(mine, sc.flats[s], best_d);
    const std::size_t dist = paths.size() + (sc.tasks[s].version != t.version ? 1 : 0);
    if (dist < best_d) {
      best_d = dist;
      best = s;
      best_paths = std::move(paths);
      if (dist == 0) break;
    }
  }
  const auto& nb = sc.tasks[best];
  std::ostringstream why, sh;
  if (nb.version != t.version) {
    why << "version " << nb.version << " -> " << t.version;
    sh << "stage version differs";
  }
  if (!best_paths.empty()) {
    if (!why.str().empty()) {
      why << "; ";
      sh << "; ";
    }
    why << "parameters differ in";
    sh << "parameters differ in";
    for (std::size_t p = 0; p < best_paths.size(); ++p) {
      const auto& path = best_paths[p];
      why << (p ? ", " : " ") << path << " (" << value_at(sc.flats[best], path) << " -> "
          << value_at(mine, path) << ")";
      if (p < 4) sh << (p ? ", " : " ") << path;
    }
    if (best_paths.size() > 4) sh << ", ...";
  }
  if (nb.version == t.version && best_paths.empty()) {
    std::string ups;
    for (std::size_t u = 0; u < t.upstream.size(); ++u) {
      auto it = wf.index.find(t.upstream[u]);
      if (it != wf.index.end() && runs[it->second]) {
        const std::string& un = u < t.upstream_names.size() ? t.upstream_names[u] : t.upstream[u];
        if (ups.find(un) == std::string::npos) ups += (ups.empty() ? "" : ", ") + un;
      }
    }
    why << "same parameters and version, different upstream keys"
        << (ups.empty() ? "" : " (upstream to run: " + ups + ")");
    sh << "upstream differs" << (ups.empty() ? "" : " (" + ups + ")");
  }
  return {why.str() + " vs cached " + nb.key.substr(0, 12), sh.str()};
}

// The plan's rows: one per task name, in the workflow's order (their stage from the first task).
class PlanNames {
 public:
  PlanNames(const Workflow& wf, Plan& plan) : plan_(plan) {
    for (const auto& nm : wf.task_names)
      for (const auto& t : wf.tasks)
        if (t.name == nm) {
          of(t);
          break;
        }
  }
  PlanName& of(const TaskSpec& t) {
    auto it = idx_.find(t.name);
    if (it == idx_.end()) {
      it = idx_.emplace(t.name, plan_.names.size()).first;
      PlanName pn;
      pn.name = t.name;
      pn.stage = t.stage;
      plan_.names.push_back(std::move(pn));
    }
    return plan_.names[it->second];
  }

 private:
  Plan& plan_;
  std::unordered_map<std::string, std::size_t> idx_;
};

// Totals and the estimate: median wall time of the stage's earlier attempts x tasks to run / jobs.
void add_up(Plan& plan, PlanSource& src, std::size_t jobs) {
  for (auto& pn : plan.names) {
    plan.total += pn.total;
    plan.cached += pn.cached;
    plan.to_run += pn.to_run;
    if (!pn.to_run) continue;
    pn.median_wall_s = src.median_wall_s(pn.stage);
    if (pn.median_wall_s) {
      pn.estimate_s = *pn.median_wall_s * double(pn.to_run) / double(std::max<std::size_t>(1, jobs));
      plan.estimate_s += pn.estimate_s;
    } else {
      plan.estimate_complete = false;
    }
  }
}

}  // namespace

std::vector<std::string> differing_paths(const Json& a, const Json& b) {
  return diff(flat(a), flat(b));
}

Plan make_plan(const Workflow& wf, PlanSource& src, const PlanOptions& opt) {
  Plan plan;
  const std::size_t n = wf.tasks.size();
  std::vector<std::string> keys;
  keys.reserve(n);
  for (const auto& t : wf.tasks) keys.push_back(t.key);
  const auto done = src.done_keys(keys);
  const auto partial = src.partial_results(keys);
  PlanNames names(wf, plan);

  // Which tasks run: not cached (or only partially), or forced by --rerun (and everything downstream).
  std::vector<char> runs(n, 0), forced(n, 0);
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = wf.tasks[i];
    bool f = opt.rerun.count(t.stage) || opt.rerun.count(t.name);
    for (const auto& u : t.upstream) {
      auto it = wf.index.find(u);
      if (it != wf.index.end() && forced[it->second]) f = true;
    }
    forced[i] = f;
    runs[i] = f || !done.count(t.key) || partial.count(t.key);
  }

  std::unordered_map<std::string, StageCache> cache;
  std::unordered_map<std::string, std::size_t> examined;  // per name
  auto stage_cache = [&](const std::string& stage) -> const StageCache& {
    auto& sc = cache[stage];
    if (!sc.loaded) {
      sc.tasks = src.tasks_of_stage(stage);
      for (const auto& s : sc.tasks) {
        sc.flats.push_back(flat(s.params));
        sc.keys.insert(s.key);
      }
      sc.loaded = true;
    }
    return sc;
  };
  for (std::size_t i = 0; i < n; ++i) {
    const auto& t = wf.tasks[i];
    PlanName& pn = names.of(t);
    ++pn.total;
    PlanTask pt;
    pt.key = t.key;
    if (!runs[i]) {
      pt.cached = true;
      ++pn.cached;
      if (opt.verbose) pn.tasks.push_back(pt);
      continue;
    }
    ++pn.to_run;
    std::string shortr;
    if (forced[i]) {
      shortr = opt.rerun.count(t.stage) || opt.rerun.count(t.name) ? "forced by --rerun"
                                                                   : "an upstream task is rerun (--rerun)";
      pt.reason = shortr;
    } else if (auto part = partial.find(t.key); part != partial.end()) {
      shortr = pt.reason = "partial result (" + describe_partial(part->second) +
                           "): recomputed if its inputs differ now, else reused";
    } else if (const auto& sc = stage_cache(t.stage); sc.keys.count(t.key)) {
      shortr = pt.reason = "no result yet (its earlier attempts failed or were cut short)";
    } else if (sc.tasks.empty()) {
      shortr = pt.reason = "no cached task of this stage";
    } else if (!opt.verbose && ++examined[t.name] * sc.tasks.size() > opt.max_comparisons) {
      shortr = pt.reason = "not examined (many tasks: use --verbose)";
    } else {
      std::tie(pt.reason, shortr) = neighbour_reason(wf, t, sc, runs);
    }
    ++pn.reasons[shortr];
    if (opt.verbose) pn.tasks.push_back(std::move(pt));
  }
  add_up(plan, src, opt.jobs);
  return plan;
}

std::string Plan::format(bool verbose) const {
  std::ostringstream o;
  std::size_t w = 4;
  for (const auto& n : names) w = std::max(w, n.name.size());
  char buf[512];
  std::snprintf(buf, sizeof buf, "  %-*s %7s %7s %7s  %s\n", int(w), "task", "total", "cached", "to run",
                "estimate");
  o << buf;
  for (const auto& n : names) {
    std::string est = "-";
    if (n.to_run) {
      if (n.median_wall_s) {
        std::snprintf(buf, sizeof buf, "%s (median %s x %zu / j)", format_duration(n.estimate_s).c_str(),
                      format_duration(*n.median_wall_s).c_str(), n.to_run);
        est = buf;
      } else {
        est = "unknown (no earlier attempt of stage " + n.stage + ")";
      }
    }
    std::snprintf(buf, sizeof buf, "  %-*s %7zu %7zu %7zu  %s\n", int(w), n.name.c_str(), n.total, n.cached,
                  n.to_run, est.c_str());
    o << buf;
    for (const auto& [r, c] : n.reasons) o << "      " << c << " to run: " << r << "\n";
    if (verbose)
      for (const auto& t : n.tasks)
        o << "      " << t.key.substr(0, 12) << "  " << (t.cached ? "cached" : "run: " + t.reason) << "\n";
  }
  std::snprintf(buf, sizeof buf, "  %-*s %7zu %7zu %7zu  %s%s\n", int(w), "all", total, cached, to_run,
                to_run ? format_duration(estimate_s).c_str() : "-",
                to_run && !estimate_complete ? " + stages without earlier attempts" : "");
  o << buf;
  return o.str();
}

}  // namespace dpiflow::run
