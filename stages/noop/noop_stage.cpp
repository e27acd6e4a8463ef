#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>

#include "engine/core/param_spec.hpp"
#include "stages/noop/register.hpp"

namespace dpiflow {
namespace {

StageOutput run_noop(const StageInput& in, StageContext&) {
  const Json& p = in.params;
  const double x = p.value("x", 0.0);
  const double sleep_s = p.value("sleep", 0.0);
  if (sleep_s > 0) std::this_thread::sleep_for(std::chrono::duration<double>(sleep_s));
  if (p.value("crash", false)) {
    std::fprintf(stderr, "noop: crash requested, calling abort()\n");
    std::fflush(stderr);
    std::abort();
  }
  if (p.value("fail", false)) {
    std::fprintf(stderr, "noop: fail requested\n");
    throw StageError("noop: failure requested by the parameter fail: true");
  }
  double sum = x;
  for (const auto& u : in.upstream)
    if (u.result.is_object() && u.result.contains("sum") && u.result["sum"].is_number())
      sum += u.result["sum"].get<double>();
  StageOutput out;
  out.result = Json{{"x", x}, {"sum", sum}, {"inputs", in.upstream.size()}};
  if (p.value("nan", false)) out.result["x"] = std::numeric_limits<double>::quiet_NaN();
  return out;
}

}  // namespace

void register_noop_stages(StageRegistry& registry) {
  StageSpec s;
  s.name = "noop";
  s.version = "1";
  s.doc = "Does nothing (or fails, sleeps, crashes, returns NaN on request): for tests and benchmarks";
  using namespace dpiflow::param;
  s.params.push_back(num("x", "", "", 0.0, std::nullopt, std::nullopt,
                         "a number carried into the result (result.sum adds upstream sums)"));
  s.params.push_back(num("sleep", "s", "", 0.0, 0.0, std::nullopt, "sleep this long before returning"));
  s.params.push_back(boolean("fail", false, "fail with a stage error (not retried)"));
  s.params.push_back(boolean("crash", false, "abort() the process running the task"));
  s.params.push_back(boolean("nan", false, "return NaN in the result (the engine must refuse it)"));
  s.run = run_noop;
  registry.add(std::move(s));
}

}  // namespace dpiflow
