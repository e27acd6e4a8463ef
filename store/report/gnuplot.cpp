#include "store/report/gnuplot.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <unistd.h>

#include "store/report/report_error.hpp"

namespace dpiflow::store::report {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

}  // namespace

std::string gp_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') out += '\'';
    if (c == '\n') {
      out += ' ';
      continue;
    }
    out += c;
  }
  return out + "'";
}

std::string gp_dquote(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

Gnuplot::Gnuplot(std::string program) : program_(std::move(program)) {
  std::string tmpl = (std::filesystem::temp_directory_path() / "dpiflow-report-XXXXXX").string();
  if (!mkdtemp(tmpl.data())) throw ReportError("cannot create a temporary folder for the plot data");
  dir_ = tmpl;
  const std::string probe =
      shell_quote(program_) + " -e 'print 1' > " + shell_quote(dir_ + "/probe.txt") + " 2>&1";
  if (std::system(probe.c_str()) != 0)
    unavailable_ =
        "gnuplot ('" + program_ +
        "') could not be run: plots are skipped, the tables are still written (Debian: apt-get install "
        "gnuplot-nox)";
}

Gnuplot::~Gnuplot() {
  std::error_code ec;
  if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
}

std::string Gnuplot::data(const std::vector<Block>& blocks) {
  const std::string path = dir_ + "/data" + std::to_string(++counter_) + ".dat";
  std::ofstream out(path);
  char buf[64];
  for (std::size_t b = 0; b < blocks.size(); ++b) {
    if (b) out << "\n\n";
    for (const auto& row : blocks[b]) {
      for (std::size_t i = 0; i < row.size(); ++i) {
        if (std::isfinite(row[i]))
          std::snprintf(buf, sizeof buf, "%.10g", row[i]);
        else
          std::snprintf(buf, sizeof buf, "NaN");
        out << (i ? " " : "") << buf;
      }
      out << "\n";
    }
    if (blocks[b].empty()) out << "NaN NaN\n";  // keep the index numbering
  }
  if (!out) throw ReportError("cannot write plot data to " + path);
  return path;
}

std::optional<std::string> Gnuplot::render(const std::string& script, int width, int height,
                                           std::string* error) {
  if (unavailable_) {
    if (error) *error = *unavailable_;
    return std::nullopt;
  }
  const int n = ++counter_;
  const std::string gp = dir_ + "/plot" + std::to_string(n) + ".gp";
  const std::string svg = dir_ + "/plot" + std::to_string(n) + ".svg";
  const std::string err = dir_ + "/plot" + std::to_string(n) + ".err";
  {
    std::ofstream out(gp);
    out << "set terminal svg size " << width << "," << height
        << " dynamic noenhanced font 'Helvetica,12' background rgb 'white'\n"
        << "set output " << gp_quote(svg) << "\n"
        << "set encoding utf8\nset datafile missing 'NaN'\n"
        << script << "\nunset output\n";
  }
  const std::string cmd = shell_quote(program_) + " " + shell_quote(gp) + " > " + shell_quote(err) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::string text = slurp(svg);
  if (rc != 0 || text.find("<svg") == std::string::npos) {
    if (error) *error = "gnuplot failed: " + slurp(err);
    return std::nullopt;
  }
  // keep the <svg ...> element only (no XML declaration or DOCTYPE inside HTML)
  text = text.substr(text.find("<svg"));
  return text;
}

}  // namespace dpiflow::store::report
