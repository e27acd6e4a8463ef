// `dpiflow report`: a small store built through Store::open + ingest (the store engineer's library), with the
// stages this build registers; the report's CSV tables must hold exactly the campaign's rows of every view.
#include <gtest/gtest.h>

#include <sqlite3.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <sys/wait.h>
#include <unistd.h>

#include "engine/core/registry.hpp"
#include "read_csv.hpp"
#include "stages/dispersion/dispersion_run.hpp"
#include "stages/dispersion/register.hpp"
#include "stages/registry.hpp"
#include "store/report/report.hpp"
#include "store/store.hpp"

namespace dpiflow {
namespace {

namespace fs = std::filesystem;
using store::report::generate_report;
using store::report::ReportError;
using store::report::ReportOptions;

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

using testing::read_csv;

std::string key_of(char campaign, int n) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "%c%063d", campaign, n);
  return buf;
}

// Keep only the columns the stage declares for the table (another engineer's stage may declare more or
// fewer).
Rows declared_only(const StageSpec& spec, const std::string& table, const std::vector<std::string>& cols,
                   const std::vector<std::vector<Json>>& rows) {
  const TableSpec* ts = nullptr;
  for (const auto& t : spec.tables)
    if (t.name == table) ts = &t;
  Rows out;
  if (!ts) return out;
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < cols.size(); ++i)
    for (const auto& c : ts->columns)
      if (c.name == cols[i]) keep.push_back(i);
  for (auto i : keep) out.columns.push_back(cols[i]);
  for (const auto& r : rows) {
    Json row = Json::array();
    for (auto i : keep) row.push_back(r[i]);
    out.data.push_back(row);
  }
  return out;
}

// Adds the rows to `out`, in the table behind the stage's view `view` (if it declares that view).
void put(StageOutput& out, const StageSpec& spec, const std::string& view,
         const std::vector<std::string>& cols, const std::vector<std::vector<Json>>& rows) {
  for (const auto& v : spec.views)
    if (v.name == view) out.tables[v.table] = declared_only(spec, v.table, cols, rows);
}

// A small campaign pair in one store: campaign "alpha" (inhaler x2, dispersion x2, surface, impacts) and
// campaign "beta" (one more inhaler + dispersion) whose rows must not appear in alpha's report.
class ReportFixture : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("dpiflow-report-test-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    store_path_ = (dir_ / "store.sqlite").string();
    register_all_stages(registry_);
  }
  void TearDown() override {
    if (std::getenv("DPIFLOW_REPORT_TEST_KEEP"))  // to look at the report a test made
      std::cout << "kept " << dir_.string() << "\n";
    else
      fs::remove_all(dir_);
  }

  void register_dispersion_only() { register_dispersion_stages(registry_); }
  bool has(const char* stage) const { return registry_.find(stage) != nullptr; }

  TaskSpec task(const std::string& key, const std::string& name, const std::string& stage, Json params,
                Json labels = Json::object()) {
    TaskSpec t;
    t.key = key;
    t.name = name;
    t.stage = stage;
    t.version = registry_.find(stage)->version;
    t.params = std::move(params);
    t.labels = std::move(labels);
    return t;
  }

  // The inhaler task's typed rows: `n` carriers, carrier i has 1 + (i % 4) wall impacts and one
  // carrier-carrier collision; carrier 3 is retained.
  UpstreamInput inhaler_rows(const std::string& key, double u, double q, int n) {
    UpstreamInput up;
    up.name = "inhaler";
    up.stage = "inhaler";
    up.key = key;
    up.params = {{"carrier", {{"diameter", 100e-6}}}, {"inlet_velocity", u}, {"flow_rate", q}};
    Rows carriers, coll;
    carriers.columns = {"carrier", "carrier_diameter_um", "exit_time_s", "retained", "n_impacts"};
    coll.columns = {"carrier",
                    "k",
                    "t_s",
                    "partner",
                    "partner_id",
                    "region",
                    "x_m",
                    "y_m",
                    "z_m",
                    "vn_m_s",
                    "vt_m_s",
                    "impact_velocity_m_s",
                    "impact_angle_deg",
                    "energy_j",
                    "energy_normal_j",
                    "carrier_diameter_um"};
    for (int i = 0; i < n; ++i) {
      const bool retained = i == 3;
      const int walls = 1 + i % 4;
      carriers.data.push_back(
          {i, 100.0, retained ? Json(nullptr) : Json(0.05 + 0.01 * i), retained ? 1 : 0, walls});
      for (int k = 1; k <= walls + 1; ++k) {
        const bool wall = k <= walls;
        const double v = 0.2 * u * (0.5 + 0.1 * ((i + 3 * k) % 7));
        const double a = 10.0 + 11.0 * ((2 * i + k) % 8);
        coll.data.push_back(
            {i, k, 0.001 * k + 1e-4 * i, wall ? "wall" : "carrier", wall ? Json(nullptr) : Json((i + 1) % n),
             "mouthpiece", 0.0, 0.0, 0.01 * k, v * std::sin(a * std::numbers::pi / 180),
             v * std::cos(a * std::numbers::pi / 180), v, a, 1e-9 * v * v, 0.5e-9 * v * v, 100.0});
      }
    }
    up.tables["inhaler_carrier"] = carriers;
    up.tables["inhaler_collision"] = coll;
    return up;
  }

  static surface::Fractions fractions(double v, double theta) {
    surface::Fractions f;
    f.aerosol_fraction = std::min(0.5, 0.02 * v * (0.5 + theta / 180.0));
    f.fpf_loaded = 0.4 * f.aerosol_fraction;
    f.dpf_loaded = 0.05;
    f.rpf_loaded = 1 - f.aerosol_fraction - f.dpf_loaded;
    f.outside_domain = v > 20;
    return f;
  }

  void add(const TaskSpec& t, StageOutput out) {
    wf_[t.key] = t;
    outputs_[t.key] = std::move(out);
  }

  // Builds both campaigns in the store with every stage this build registers.
  void build_store() {
    const std::string alpha = "alpha", beta = "beta";
    int n = 0;
    std::map<std::string, std::vector<std::string>> members;
    if (has("impact")) {
      const StageSpec& s = *registry_.find("impact");
      for (double v : {5.0, 10.0, 20.0})
        for (double a : {30.0, 60.0, 90.0})
          for (int o : {0, 1}) {
            const auto k = key_of('a', ++n);
            auto f = fractions(v, a);
            StageOutput out;
            out.result = {{"fpf_loaded", f.fpf_loaded + 0.001 * o},
                          {"rpf_loaded", f.rpf_loaded},
                          {"dpf_loaded", f.dpf_loaded},
                          {"aerosol_fraction", f.aerosol_fraction},
                          {"fpf_aerosol", 0.4}};
            put(out, s, "impact",
                {"aerosol_fraction", "fpf_aerosol", "fpf_loaded", "rpf_loaded", "dpf_loaded"},
                {{f.aerosol_fraction, 0.4, f.fpf_loaded + 0.001 * o, f.rpf_loaded, f.dpf_loaded}});
            std::vector<std::vector<Json>> series, frags;
            for (int i = 0; i <= 20; ++i) {
              const double t = 1e-6 * i, x = 1 - std::exp(-i / 5.0);
              series.push_back(
                  {t, 1 - x * (f.aerosol_fraction + f.dpf_loaded), x * f.dpf_loaded, x * f.aerosol_fraction});
            }
            for (int i = 1; i <= 6; ++i)
              frags.push_back({i * i, 2.0 * std::cbrt(i * i), 2.3 * std::cbrt(i * i), 1.0, 1.0});
            put(out, s, "impact_series", {"t_s", "rpf", "dpf", "af"}, series);
            put(out, s, "fragment", {"n", "d_v_um", "d_a_um", "fine_dv", "fine_da"}, frags);
            add(task(k, "impact", "impact",
                     {{"carrier", {{"diameter", 100e-6}}},
                      {"velocity", v},
                      {"angle", a * std::numbers::pi / 180},
                      {"orientation", o}}),
                out);
            members[alpha].push_back(k);
          }
    }
    if (has("surface")) {
      const StageSpec& s = *registry_.find("surface");
      const auto k = key_of('a', ++n);
      StageOutput out;
      out.result = {{"carrier_diameter", 100e-6},
                    {"variables", {{"v", "velocity_m_s"}, {"theta", "angle_deg"}}}};
      std::vector<std::vector<Json>> fit, coef;
      for (const char* r : {"fpf_loaded", "rpf_loaded", "dpf_loaded", "aerosol_fraction"}) {
        fit.push_back({r,     "a + b*v + c*theta^2",
                       18,    3,
                       0.9,   0.88,
                       0.01,  0.012,
                       "loo", 10.0,
                       "qr",  1e-12,
                       0,     5.0,
                       20.0,  30.0,
                       90.0,  100.0,
                       0.0,   ""});
        const double b = std::string(r) == "rpf_loaded" ? -0.02 : 0.01;
        coef.push_back({r, "a", 0.01, 0.001, 100.0});
        coef.push_back({r, "b", b, 0.001, 100.0});
        coef.push_back({r, "c", 1e-6, 1e-7, 100.0});
      }
      put(out, s, "surface",
          {"response",
           "model",
           "n",
           "p",
           "r2",
           "adj_r2",
           "rmse",
           "cv_rmse",
           "cv_method",
           "cond",
           "solver",
           "ceres_agreement",
           "constant_response",
           "v_min_m_s",
           "v_max_m_s",
           "theta_min_deg",
           "theta_max_deg",
           "carrier_diameter_um",
           "threshold_velocity_m_s",
           "ceres_summary"},
          fit);
      put(out, s, "surface_coef", {"response", "name", "value", "std_error", "carrier_diameter_um"}, coef);
      add(task(k, "surface", "surface", {{"model", "a + b*v + c*theta^2"}}), out);
      members[alpha].push_back(k);
    }
    if (has("inhaler") && has("dispersion")) {
      const StageSpec& s = *registry_.find("inhaler");
      struct Run {
        std::string campaign;
        double u, q;
        int carriers;
      };
      for (const Run& r :
           {Run{alpha, 30, 1.4e-3, 12}, Run{alpha, 50, 2.3e-3, 16}, Run{beta, 40, 1.8e-3, 9}}) {
        const auto ki = key_of(r.campaign[0], ++n);
        const auto up = inhaler_rows(ki, r.u, r.q, r.carriers);
        StageOutput io;
        io.result = {{"carriers", r.carriers}};
        const Rows& cc = up.tables.at("inhaler_collision");
        const Rows& ca = up.tables.at("inhaler_carrier");
        std::vector<std::vector<Json>> crow, arow;
        for (const auto& x : cc.data) crow.push_back(std::vector<Json>(x.begin(), x.end()));
        for (const auto& x : ca.data) arow.push_back(std::vector<Json>(x.begin(), x.end()));
        put(io, s, "collision", cc.columns, crow);
        put(io, s, "carrier_exit", ca.columns, arow);
        add(task(ki, "inhaler", "inhaler", up.params), io);
        members[r.campaign].push_back(ki);

        dispersion::SurfaceRealisations surf;
        surf.fitted.add(100e-6, fractions);
        dispersion::JoinSettings js;
        js.bootstrap_samples = 200;
        const auto kd = key_of(r.campaign[0], ++n);
        auto dt = task(kd, "dispersion", "dispersion", Json::object());
        dt.upstream = {ki};
        dt.upstream_names = {"inhaler"};
        auto out = dispersion::join_output(dispersion::read_inhaler(up), surf, js);
        fpf_by_key_[kd] = out.result["fpf_loaded"].get<double>();
        add(dt, std::move(out));
        members[r.campaign].push_back(kd);
      }
    } else if (has("dispersion")) {
      // no inhaler stage in this build: dispersion rows alone (their upstream is then absent from the store)
      for (const auto& [c, u, m] :
           {std::tuple{alpha, 30.0, 12}, std::tuple{alpha, 50.0, 16}, std::tuple{beta, 40.0, 9}}) {
        const auto up = inhaler_rows(key_of('z', ++n), u, u * 4.6e-5, m);
        dispersion::SurfaceRealisations surf;
        surf.fitted.add(100e-6, fractions);
        dispersion::JoinSettings js;
        js.bootstrap_samples = 200;
        const auto kd = key_of(c[0], ++n);
        auto out = dispersion::join_output(dispersion::read_inhaler(up), surf, js);
        fpf_by_key_[kd] = out.result["fpf_loaded"].get<double>();
        add(task(kd, "dispersion", "dispersion", Json::object()), std::move(out));
        members[c].push_back(kd);
      }
    }

    auto st = store::Store::open(store_path_, store::Store::Mode::Coordinator, &registry_);
    for (const auto& [campaign, keys] : members) {
      Workflow wf;
      wf.file = "";
      wf.campaign = campaign;
      wf.store_path = store_path_;
      for (const auto& k : keys) {
        wf.index[k] = wf.tasks.size();
        wf.tasks.push_back(wf_.at(k));
      }
      st->register_campaign(wf);
    }
    std::vector<store::FinishedTask> batch;
    for (auto& [key, out] : outputs_) {
      store::AttemptInfo info;
      info.executor = "inline";
      info.host = "test";
      info.dpiflow_version = "test";
      info.stage_version = wf_.at(key).version;
      store::FinishedTask ft;
      ft.key = key;
      ft.attempt = st->begin_attempt(key, info);
      info.status = store::AttemptStatus::Ok;
      info.wall_s = 0.01;
      ft.info = info;
      ft.output = out;
      batch.push_back(std::move(ft));
    }
    st->ingest(batch);
  }

  // Every row of a view for a campaign, read straight from SQLite.
  std::vector<std::vector<std::string>> store_rows(const std::string& view, const std::string& campaign,
                                                   std::vector<int>* types) {
    sqlite3* db = nullptr;
    EXPECT_EQ(sqlite3_open_v2(store_path_.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
    const std::string sql =
        "SELECT * FROM \"" + view + "\" WHERE key IN (SELECT key FROM campaign_task WHERE campaign = ?1)";
    sqlite3_stmt* st = nullptr;
    EXPECT_EQ(sqlite3_prepare_v2(db, sql.c_str(), -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
    sqlite3_bind_text(st, 1, campaign.c_str(), -1, SQLITE_TRANSIENT);
    std::vector<std::vector<std::string>> rows;
    std::vector<std::string> header;
    for (int c = 0; c < sqlite3_column_count(st); ++c) header.push_back(sqlite3_column_name(st, c));
    rows.push_back(header);
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int c = 0; c < sqlite3_column_count(st); ++c) {
        const int t = sqlite3_column_type(st, c);
        if (types) types->push_back(t);
        if (t == SQLITE_NULL)
          row.push_back("");
        else if (t == SQLITE_FLOAT) {
          char buf[64];
          std::snprintf(buf, sizeof buf, "%a",
                        sqlite3_column_double(st, c));  // exact, compared after parsing
          row.push_back(buf);
        } else
          row.push_back(reinterpret_cast<const char*>(sqlite3_column_text(st, c)));
      }
      rows.push_back(row);
    }
    sqlite3_finalize(st);
    sqlite3_close(db);
    return rows;
  }

  fs::path dir_;
  std::string store_path_;
  StageRegistry registry_;
  std::map<std::string, TaskSpec> wf_;
  std::map<std::string, StageOutput> outputs_;
  std::map<std::string, double> fpf_by_key_;
};

// A CSV cell against a store cell: reals compared as doubles (the CSV carries 17 significant digits).
bool same_cell(const std::string& csv, const std::string& db) {
  if (csv == db) return true;
  if (db.rfind("0x", 0) == 0 || db.rfind("-0x", 0) == 0)
    return std::strtod(csv.c_str(), nullptr) == std::strtod(db.c_str(), nullptr);
  return false;
}

TEST_F(ReportFixture, TablesMatchTheStoreRowsOfTheCampaign) {
  if (!has("dispersion")) GTEST_SKIP() << "the dispersion stage is not registered in this build";
  build_store();
  ReportOptions o;
  o.store_path = store_path_;
  o.campaign = "alpha";
  o.out_dir = (dir_ / "out").string();
  const auto res = generate_report(o);
  ASSERT_TRUE(fs::exists(dir_ / "out" / "report.html"));
  ASSERT_TRUE(fs::exists(dir_ / "out" / "summary.md"));
  ASSERT_FALSE(res.tables.empty());
  std::set<std::string> seen;
  for (const auto& t : res.tables) {
    seen.insert(t.view);
    const auto csv = read_csv(slurp(t.path));
    const auto db = store_rows(t.view, "alpha", nullptr);
    ASSERT_EQ(csv.size(), db.size()) << t.view;
    ASSERT_EQ(csv.size(), t.rows + 1) << t.view;
    EXPECT_EQ(csv[0], db[0]) << t.view << ": header";
    // as multisets of rows (neither side promises an order)
    auto a = csv, b = db;
    // compare row by row after matching each CSV row to an identical store row
    std::vector<bool> used(b.size(), false);
    for (std::size_t i = 1; i < a.size(); ++i) {
      bool found = false;
      for (std::size_t j = 1; j < b.size() && !found; ++j) {
        if (used[j] || a[i].size() != b[j].size()) continue;
        bool eq = true;
        for (std::size_t c = 0; c < a[i].size() && eq; ++c) eq = same_cell(a[i][c], b[j][c]);
        if (eq) used[j] = found = true;
      }
      EXPECT_TRUE(found) << t.view << ": CSV row " << i << " has no identical store row";
    }
  }
  // the dispersion view: exactly alpha's two tasks, with the join's numbers, and nothing of beta
  ASSERT_TRUE(seen.count("dispersion"));
  const auto csv = read_csv(slurp(dir_ / "out" / "tables" / "dispersion.csv"));
  ASSERT_EQ(csv.size(), 3u);
  const auto kcol = std::find(csv[0].begin(), csv[0].end(), "key") - csv[0].begin();
  const auto fcol = std::find(csv[0].begin(), csv[0].end(), "fpf_loaded") - csv[0].begin();
  for (std::size_t i = 1; i < csv.size(); ++i) {
    const std::string key = csv[i][std::size_t(kcol)];
    EXPECT_EQ(key[0], 'a') << "a row of campaign beta leaked into alpha's report";
    ASSERT_TRUE(fpf_by_key_.count(key));
    EXPECT_EQ(std::strtod(csv[i][std::size_t(fcol)].c_str(), nullptr), fpf_by_key_[key]);
  }
  // summary: the FPF table and every section with a status
  const std::string md = slurp(dir_ / "out" / "summary.md");
  EXPECT_NE(md.find("FPF table"), std::string::npos);
  EXPECT_NE(md.find("| carrier [um] |"), std::string::npos);
  EXPECT_EQ(res.sections.size(), 7u);
  EXPECT_FALSE(res.fpf_table.empty());
}

TEST_F(ReportFixture, PlotsAreInlinedAndStateCampaignAndCounts) {
  if (!has("dispersion")) GTEST_SKIP() << "the dispersion stage is not registered in this build";
  if (std::system("gnuplot -e 'print 1' > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "gnuplot is not installed (Debian: gnuplot-nox); the plot test needs it";
  build_store();
  ReportOptions o;
  o.store_path = store_path_;
  o.campaign = "alpha";
  o.out_dir = (dir_ / "out").string();
  const auto res = generate_report(o);
  EXPECT_TRUE(res.warnings.empty()) << res.warnings.front();
  const std::string html = slurp(res.html_path);
  std::size_t svgs = 0;
  for (auto p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) ++svgs;
  std::size_t rendered = 0;
  for (const auto& s : res.sections) rendered += s.rendered;
  EXPECT_GE(rendered, 3u);  // at least the two FPF plots and FPF_emitted against FPF_loaded
  EXPECT_EQ(svgs, rendered);
  EXPECT_EQ(html.find("<?xml"), std::string::npos) << "SVG must be inlined without its XML declaration";
  EXPECT_EQ(html.find("<script src"), std::string::npos);  // self-contained
  EXPECT_EQ(html.find("<img src"), std::string::npos);
  for (const auto& s : res.sections)
    if (s.title.find("FPF_loaded against carrier size") != std::string::npos) {
      EXPECT_EQ(s.status, "ok");
      EXPECT_EQ(s.rendered, 2u);
    }
  EXPECT_NE(html.find("campaign alpha; 2 dispersion tasks, 28 carriers"), std::string::npos);
  // the fitted surfaces as contour maps (the paper's Fig. 7): one per response next to its line plot
  std::size_t maps = 0;
  for (auto p = html.find("<svg"); p != std::string::npos; p = html.find("<svg", p + 1)) {
    const std::string svg = html.substr(p, html.find("</svg>", p) - p);
    if (svg.find("over impact velocity and angle: fitted surface") == std::string::npos) continue;
    ++maps;
    EXPECT_NE(svg.find("campaign alpha; fitted surface (raw fit), contours every 0.1"), std::string::npos);
  }
  for (const auto& s : res.sections)
    if (s.title.find("FPF, RPF and DPF against impact velocity") != std::string::npos) {
      EXPECT_EQ(s.rendered, s.plots);
      EXPECT_EQ(maps, 3u) << "one map per fitted response (fpf, rpf, dpf) of the one carrier size";
      EXPECT_EQ(s.plots, 6u);
    }
}

TEST_F(ReportFixture, WithoutGnuplotTheTablesAreStillWritten) {
  if (!has("dispersion")) GTEST_SKIP() << "the dispersion stage is not registered in this build";
  build_store();
  ReportOptions o;
  o.store_path = store_path_;
  o.campaign = "alpha";
  o.out_dir = (dir_ / "out").string();
  o.gnuplot = (dir_ / "no-such-gnuplot").string();
  const auto res = generate_report(o);
  ASSERT_FALSE(res.warnings.empty());
  EXPECT_NE(res.warnings.front().find("could not be run"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir_ / "out" / "tables" / "dispersion.csv"));
  EXPECT_NE(slurp(res.html_path).find("plot not rendered"), std::string::npos);
  EXPECT_NE(slurp(res.summary_path).find("gnuplot"), std::string::npos);
}

TEST_F(ReportFixture, MissingViewsAreReportedNotAnError) {
  // a registry with the dispersion stage only: every other section's views are missing from the store
  if (!has("dispersion")) GTEST_SKIP() << "the dispersion stage is not registered in this build";
  registry_ = StageRegistry();
  register_dispersion_only();
  build_store();
  ReportOptions o;
  o.store_path = store_path_;
  o.campaign = "alpha";
  o.out_dir = (dir_ / "out").string();
  o.plots = false;
  const auto res = generate_report(o);
  int missing = 0;
  for (const auto& s : res.sections) missing += s.status == "missing" ? 1 : 0;
  EXPECT_EQ(missing, 5);  // impact series, fragments, surfaces, collisions, energy
  EXPECT_NE(slurp(res.summary_path).find("view impact_series is not in this store"), std::string::npos);
}

TEST_F(ReportFixture, UnknownCampaignOrStoreIsAClearError) {
  if (!has("dispersion")) GTEST_SKIP() << "the dispersion stage is not registered in this build";
  build_store();
  ReportOptions o;
  o.store_path = store_path_;
  o.campaign = "alpah";
  o.out_dir = (dir_ / "out").string();
  try {
    generate_report(o);
    FAIL() << "no error";
  } catch (const ReportError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("no campaign 'alpah'"), std::string::npos) << m;
    EXPECT_NE(m.find("did you mean 'alpha'"), std::string::npos) << m;
  }
  o.store_path = (dir_ / "nothing.sqlite").string();
  o.campaign = "alpha";
  EXPECT_THROW(generate_report(o), ReportError);
}

TEST_F(ReportFixture, CommandLine) {
  if (!has("dispersion")) GTEST_SKIP() << "the dispersion stage is not registered in this build";
  build_store();
  const std::string out = (dir_ / "cli").string(), log = (dir_ / "cli.log").string();
  const std::string cmd = std::string(DPIFLOW_BIN) + " report alpha --store " + store_path_ + " --out " +
                          out + " > " + log + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(log);
  const std::string text = slurp(log);
  EXPECT_NE(text.find("FPF table, campaign alpha"), std::string::npos) << text;
  EXPECT_NE(text.find("report: " + out + "/report.html"), std::string::npos) << text;
  const std::string bad = std::string(DPIFLOW_BIN) + " report nope --store " + store_path_ + " --out " + out +
                          " > " + log + " 2>&1";
  const int rc = std::system(bad.c_str());
  EXPECT_TRUE(WIFEXITED(rc));
  EXPECT_EQ(WEXITSTATUS(rc), 2) << slurp(log);
  EXPECT_NE(slurp(log).find("no campaign 'nope'"), std::string::npos);
}

}  // namespace
}  // namespace dpiflow
