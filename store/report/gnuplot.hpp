// Rendering plots with gnuplot (Debian: gnuplot-nox) to SVG. Data reach gnuplot through files in a private
// temporary folder, never through the command line; the SVG text is read back for inlining into report.html.
#pragma once
#include <optional>
#include <string>
#include <vector>

namespace dpiflow::store::report {

// A data block: rows of numbers (NaN is written as "NaN", which gnuplot skips).
using Block = std::vector<std::vector<double>>;

class Gnuplot {
 public:
  explicit Gnuplot(std::string program = "gnuplot");
  ~Gnuplot();  // removes the temporary folder
  Gnuplot(const Gnuplot&) = delete;
  Gnuplot& operator=(const Gnuplot&) = delete;

  // nullopt if gnuplot runs; otherwise why not ("gnuplot not found on PATH ...").
  const std::optional<std::string>& unavailable() const { return unavailable_; }
  // Write blocks (gnuplot `index` 0, 1, ...) to a new data file; returns its path for the script.
  std::string data(const std::vector<Block>& blocks);
  // Run `script` (without terminal/output lines) and return the SVG text; on failure *error says why.
  std::optional<std::string> render(const std::string& script, int width, int height, std::string* error);

 private:
  std::string program_;
  std::string dir_;
  int counter_ = 0;
  std::optional<std::string> unavailable_;
};

// A string literal for a gnuplot script: single-quoted, embedded single quotes doubled.
std::string gp_quote(const std::string& s);
// A double-quoted gnuplot string (backslash escapes): line breaks in titles become \n.
std::string gp_dquote(const std::string& s);

}  // namespace dpiflow::store::report
