#include "store/report/report.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "engine/core/registry.hpp"
#include "engine/core/version.hpp"
#include "store/report/gnuplot.hpp"
#include "store/report/report_db.hpp"
#include "store/report/sections.hpp"

namespace dpiflow::store::report {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out << text;
    out.flush();
    if (!out) throw ReportError("cannot write " + tmp.string());
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw ReportError("cannot write " + path.string() + ": " + ec.message());
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::string num(const Json& v, int digits = 4) {
  if (v.is_null()) return "";
  if (v.is_number_integer()) return std::to_string(v.get<std::int64_t>());
  if (v.is_number()) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.*g", digits, v.get<double>());
    return buf;
  }
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string utc_now() {
  const std::time_t t = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

// The FPF table: the dispersion view's main columns, sorted by carrier size then flow.
struct MdTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

MdTable fpf_table(const ViewData& v) {
  MdTable t;
  if (!v.exists || v.empty()) return t;
  struct Col {
    const char* name;
    const char* title;
  };
  const Col cols[] = {{"carrier_diameter_um", "carrier [um]"},
                      {"flow_rate_l_min", "flow [L/min]"},
                      {"inlet_velocity_m_s", "inlet [m/s]"},
                      {"fpf_loaded", "FPF_loaded"},
                      {"fpf_loaded_lo", "lo"},
                      {"fpf_loaded_hi", "hi"},
                      {"fpf_emitted", "FPF_emitted"},
                      {"device_deposition", "device dep."},
                      {"on_carriers_exit", "on exiting carriers"},
                      {"on_carriers_retained", "on retained carriers"},
                      {"n_carriers", "carriers"},
                      {"n_collisions", "collisions"},
                      {"n_out_of_domain", "out of domain"}};
  std::vector<int> idx;
  for (const auto& c : cols)
    if (v.col(c.name) >= 0) {
      t.header.push_back(c.title);
      idx.push_back(v.col(c.name));
    }
  std::vector<std::size_t> order(v.rows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  auto key = [&](std::size_t r) {
    auto x = [&](const char* c) {
      const double d = v.num(r, v.col(c));
      return std::isfinite(d) ? d : -1.0;
    };
    return std::make_tuple(x("carrier_diameter_um"), x("flow_rate_l_min"), x("inlet_velocity_m_s"));
  };
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  for (std::size_t r : order) {
    std::vector<std::string> row;
    for (int c : idx) row.push_back(num(v.rows[r][std::size_t(c)]));
    t.rows.push_back(row);
  }
  return t;
}

std::string markdown(const MdTable& t) {
  if (t.header.empty()) return "";
  std::string out = "|";
  for (const auto& h : t.header) out += " " + h + " |";
  out += "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) out += "---|";
  out += "\n";
  for (const auto& r : t.rows) {
    out += "|";
    for (const auto& c : r) out += " " + c + " |";
    out += "\n";
  }
  return out;
}

std::string html_table(const MdTable& t) {
  std::string out = "<table><thead><tr>";
  for (const auto& h : t.header) out += "<th>" + html_escape(h) + "</th>";
  out += "</tr></thead><tbody>\n";
  for (const auto& r : t.rows) {
    out += "<tr>";
    for (const auto& c : r) out += "<td>" + html_escape(c) + "</td>";
    out += "</tr>\n";
  }
  return out + "</tbody></table>\n";
}

// Tasks of the campaign per stage: total and with a stored result.
MdTable task_counts(ReportDb& db, const std::string& campaign) {
  MdTable t;
  t.header = {"stage", "tasks", "with result"};
  const auto rows = db.select(
      "SELECT task.stage, count(*), count(result.key) FROM campaign_task ct JOIN task ON task.key = ct.key "
      "LEFT JOIN result ON result.key = ct.key WHERE ct.campaign = ?1 GROUP BY task.stage ORDER BY "
      "task.stage",
      {campaign});
  for (const auto& r : rows) t.rows.push_back({num(r[0]), num(r[1]), num(r[2])});
  return t;
}

const char* kCss = R"css(
body{font-family:Helvetica,Arial,sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}
h1{font-size:1.6em}h2{font-size:1.25em;border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}th,td{border:1px solid #ccc;padding:.25em .6em;text-align:right}
th{background:#f3f3f3}.status{font-size:.85em;padding:.1em .5em;border-radius:.3em;background:#eee}
.missing,.empty{background:#fde2c8}.partial{background:#fff3bf}.ok{background:#d3f9d8}
figure{margin:1em 0}figcaption{font-size:.85em;color:#555}.note{font-size:.9em;color:#444}
.error{color:#a00;font-size:.9em}svg{max-width:100%;height:auto}
)css";

}  // namespace

ReportResult generate_report(const ReportOptions& options) {
  if (options.campaign.empty()) throw ReportError("no campaign given");
  if (options.out_dir.empty()) throw ReportError("no output folder given (--out DIR)");
  ReportDb db(options.store_path);
  const auto campaigns = db.campaigns();
  if (std::find(campaigns.begin(), campaigns.end(), options.campaign) == campaigns.end()) {
    std::string msg = "store " + options.store_path + " has no campaign '" + options.campaign + "'";
    const std::string hint = nearest(options.campaign, campaigns);
    if (!hint.empty()) msg += " (did you mean '" + hint + "'?)";
    std::string known;
    for (const auto& c : campaigns) known += (known.empty() ? "" : ", ") + c;
    msg += "; campaigns: " + (known.empty() ? std::string("none") : known);
    throw ReportError(msg);
  }

  ReportResult res;
  const fs::path out(options.out_dir);
  std::error_code ec;
  fs::create_directories(out / "tables", ec);
  if (ec) throw ReportError("cannot create " + (out / "tables").string() + ": " + ec.message());
  res.out_dir = out.string();

  // every view, filtered by the campaign, as CSV
  SectionContext ctx;
  ctx.campaign = options.campaign;
  ctx.db = &db;
  // Every view is streamed to its CSV; only the views the sections read are loaded, and the collision log (a
  // paper campaign's is millions of rows) with the columns its plots need only.
  static const std::map<std::string, std::vector<std::string>> kRead = {
      {"impact", {}},
      {"impact_series", {}},
      {"fragment", {}},
      {"surface", {}},
      {"surface_coef", {}},
      {"surface_grid", {}},
      {"carrier_exit", {"key", "carrier"}},
      {"dispersion", {}},
      {"collision",
       {"key", "carrier", "partner", "t_s", "impact_velocity_m_s", "impact_angle_deg", "energy_j",
        "carrier_diameter_um", "flow_rate_l_min", "inlet_velocity_m_s"}}};
  // One read transaction: the CSVs and the plots see the same snapshot while a coordinator keeps writing.
  db.select("BEGIN", {});
  for (const auto& name : db.views()) {
    const fs::path csv = out / "tables" / (name + ".csv");
    const std::size_t rows = db.write_view_csv(name, options.campaign, csv.string());
    res.tables.push_back({name, csv.string(), rows});
    auto it = kRead.find(name);
    if (it != kRead.end()) ctx.views.emplace(name, db.view(name, options.campaign, it->second));
  }
  db.select("COMMIT", {});

  std::unique_ptr<Gnuplot> gp;
  if (options.plots) {
    gp = std::make_unique<Gnuplot>(options.gnuplot);
    if (gp->unavailable()) res.warnings.push_back(*gp->unavailable());
  } else {
    gp = std::make_unique<Gnuplot>("/nonexistent/dpiflow-no-plots");
  }
  ctx.gnuplot = gp.get();
  auto sections = build_sections(ctx);

  const MdTable fpf = fpf_table(ctx.view("dispersion"));
  res.fpf_table = markdown(fpf);
  const MdTable tasks = task_counts(db, options.campaign);
  const std::string when = utc_now();

  // ---- summary.md
  std::ostringstream md;
  md << "# dpiflow report: campaign " << options.campaign << "\n\n"
     << "Store `" << options.store_path << "`, generated " << when << " by dpiflow " << version() << ".\n\n"
     << "## Tasks\n\n"
     << markdown(tasks) << "\n## FPF table (view `dispersion`)\n\n"
     << (fpf.header.empty() ? std::string("No dispersion results for this campaign.\n") : markdown(fpf))
     << "\nFractions are of the loaded drug; `lo`/`hi` bound FPF_loaded (bootstrap interval, see the view's "
        "ci_level and ci_source).\n\n## Sections\n\n";
  for (const auto& s : sections) {
    std::size_t rendered = 0;
    for (const auto& p : s.plots) rendered += p.svg.empty() ? 0 : 1;
    res.sections.push_back({s.title, s.status, s.plots.size(), rendered});
    md << "- **" << s.title << "** (" << s.status << ", " << rendered << " of " << s.plots.size()
       << " plots rendered; views:";
    for (const auto& v : s.views) md << " `" << v << "`";
    md << ")\n";
    for (const auto& n : s.notes) md << "  - " << n << "\n";
    for (const auto& p : s.plots)
      if (!p.error.empty() && p.error != (gp->unavailable() ? *gp->unavailable() : std::string())) {
        res.warnings.push_back(s.title + ": " + p.title + ": " + p.error);
        md << "  - plot not rendered: " << p.title << ": " << p.error << "\n";
      }
  }
  if (gp->unavailable() && options.plots) md << "\n" << *gp->unavailable() << "\n";
  if (!options.plots) md << "\nPlots were not requested (--no-plots).\n";
  md << "\n## Tables (`tables/`, CSV, one per view, rows of this campaign)\n\n| view | rows |\n|---|---|\n";
  for (const auto& t : res.tables)
    md << "| [" << t.view << "](tables/" << t.view << ".csv) | " << t.rows << " |\n";
  res.summary_path = (out / "summary.md").string();
  write_text(out / "summary.md", md.str());

  // ---- report.html
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>dpiflow report: "
    << html_escape(options.campaign) << "</title><style>" << kCss << "</style></head><body>\n"
    << "<h1>dpiflow report: campaign " << html_escape(options.campaign)
    << "</h1>\n<p class=\"note\">Store <code>" << html_escape(options.store_path) << "</code>, generated "
    << when << " by dpiflow " << html_escape(version())
    << ". Tables: <code>tables/*.csv</code> next to this file.</p>\n";
  for (const auto& w : res.warnings) h << "<p class=\"error\">" << html_escape(w) << "</p>\n";
  h << "<h2>Tasks</h2>\n" << html_table(tasks) << "<h2>FPF table</h2>\n";
  if (fpf.header.empty())
    h << "<p class=\"note\">No dispersion results for this campaign.</p>\n";
  else
    h << html_table(fpf)
      << "<p class=\"note\">Fractions of the loaded drug; lo/hi: bootstrap interval of FPF_loaded.</p>\n";
  for (const auto& s : sections) {
    h << "<h2 id=\"" << s.id << "\">" << html_escape(s.title) << " <span class=\"status " << s.status << "\">"
      << s.status << "</span></h2>\n<p class=\"note\">views:";
    for (const auto& v : s.views) h << " <code>" << v << "</code>";
    h << "</p>\n";
    for (const auto& n : s.notes) h << "<p class=\"note\">" << html_escape(n) << "</p>\n";
    for (const auto& p : s.plots) {
      h << "<figure>";
      if (!p.svg.empty())
        h << p.svg;
      else if (!options.plots)
        h << "<p class=\"note\">plot not rendered (--no-plots)</p>";
      else
        h << "<p class=\"error\">plot not rendered: " << html_escape(p.error) << "</p>";
      h << "<figcaption>" << html_escape(p.title) << ". " << html_escape(p.caption)
        << "</figcaption></figure>\n";
    }
  }
  h << "<h2>Tables</h2>\n<table><thead><tr><th>view</th><th>rows</th></tr></thead><tbody>\n";
  for (const auto& t : res.tables)
    h << "<tr><td><a href=\"tables/" << t.view << ".csv\">" << t.view << "</a></td><td>" << t.rows
      << "</td></tr>\n";
  h << "</tbody></table>\n</body></html>\n";
  res.html_path = (out / "report.html").string();
  write_text(out / "report.html", h.str());
  return res;
}

}  // namespace dpiflow::store::report
