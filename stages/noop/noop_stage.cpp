#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <thread>
#include <vector>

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

// The `rows` stage: N synthetic rows shaped like stage II's collision rows (2 integers, 2 texts, 1 integer,
// 11 reals), for the streaming benchmark (bench/engine_stream.sh) and tests. Deterministic in (seed, row).
StageOutput run_rows(const StageInput& in, StageContext& ctx) {
  const Json& p = in.params;
  const auto n = p.value("rows", std::int64_t(1000));
  const auto seed = std::uint64_t(p.value("seed", std::int64_t(1)));
  const bool stream = p.value("stream", true);
  const std::int64_t fail_after = p.value("fail_after", std::int64_t(-1));
  static const std::vector<std::string> columns = {
      "carrier", "k",      "t_s",   "partner",   "partner_id", "region",          "x_m",        "y_m", "z_m",
      "vn_m_s",  "vt_m_s", "v_m_s", "angle_deg", "energy_j",   "energy_normal_j", "diameter_um"};
  static const char* const regions[] = {"chamber_base", "side_wall", "chamber_top", "grid_face", "barrel"};
  StageContext local;
  RowWriter& w = (stream ? ctx : local).rows("rows_row", columns);
  std::uint64_t x = seed * 0x9E3779B97F4A7C15ull + 1;
  auto next = [&x] {  // xorshift64*: a cheap deterministic stream of numbers in [0, 1)
    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    return double((x * 0x2545F4914F6CDD1Dull) >> 11) * 0x1.0p-53;
  };
  double sum_v = 0;
  for (std::int64_t r = 0; r < n; ++r) {
    if (r == fail_after) throw StageError("rows: failure requested after " + std::to_string(r) + " rows");
    const double v = 20 * next(), a = 90 * next();
    sum_v += v;
    w.append({r % 1000, r / 1000 + 1, 1e-4 * double(r), (r & 1) ? "carrier" : "wall", r % 7, regions[r % 5],
              next() * 1e-2, next() * 1e-2, next() * 3e-2, v * 0.5, v * 0.8, v, a, 1e-9 * v * v,
              5e-10 * v * v, 100 + 30 * next()});
  }
  StageOutput out;
  out.result = Json{{"rows", n}, {"mean_v_m_s", n > 0 ? sum_v / double(n) : 0.0}};
  if (!stream) out.tables = local.take_rows();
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

  StageSpec r;
  r.name = "rows";
  r.version = "1";
  r.doc =
      "Produces N synthetic rows shaped like stage II's collision rows: for the streaming benchmark and "
      "tests";
  r.params.push_back(integer("rows", 1000, 0.0, 1e10, "how many rows"));
  r.params.push_back(integer("seed", 1, 0.0, std::nullopt, "seed of the synthetic values"));
  r.params.push_back(boolean("stream", true,
                             "stream the rows through the context's sink (false: return them as a table in "
                             "memory, the path before streaming)"));
  r.params.push_back(integer("fail_after", -1, -1.0, std::nullopt,
                             "fail with a stage error after this many rows (-1: never)"));
  auto C = [](const std::string& n, ColumnType t) { return ColumnSpec{n, t, ""}; };
  const auto R = ColumnType::Real, I = ColumnType::Integer, T = ColumnType::Text;
  r.tables.push_back(
      TableSpec{"rows_row",
                {C("carrier", I), C("k", I), C("t_s", R), C("partner", T), C("partner_id", I), C("region", T),
                 C("x_m", R), C("y_m", R), C("z_m", R), C("vn_m_s", R), C("vt_m_s", R), C("v_m_s", R),
                 C("angle_deg", R), C("energy_j", R), C("energy_normal_j", R), C("diameter_um", R)},
                "synthetic rows, one per generated impact"});
  r.views.push_back(ViewSpec{"synthetic_row", "rows_row", {}, false, "the rows stage's synthetic rows"});
  r.run = run_rows;
  registry.add(std::move(r));
}

}  // namespace dpiflow
