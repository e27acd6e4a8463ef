// Every view of a campaign's store as text, to compare two runs of the same campaign column by column (what
// an attempt cost left out): the fault-injection and the executor tests check that a resumed run, or a run on
// another executor, holds exactly the tables of a plain one.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "cli_util.hpp"

namespace dpiflow::testing {

// Columns that differ between two runs of the same task by nature: what an attempt cost.
inline bool is_cost_column(const std::string& c) {
  return c == "wall_s" || c == "cpu_s" || c == "peak_rss_mb";
}

inline std::vector<std::string> csv_lines(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();  // CSV lines end in CRLF (RFC 4180)
    if (!l.empty()) out.push_back(l);
  }
  return out;
}

inline std::vector<std::string> csv_split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  return out;
}

// Every view of the store: view -> column -> its cells, rows sorted by the whole row without cost columns.
using Tables = std::map<std::string, std::map<std::string, std::vector<std::string>>>;

inline Tables final_tables(const std::string& wf, const std::string& store) {
  Tables out;
  auto views =
      dpiflow({"sql", "--store", store, "SELECT name FROM typed_view ORDER BY name", "--format", "csv"});
  EXPECT_EQ(views.code, 0) << views.err;
  auto names = csv_lines(views.out);
  EXPECT_GT(names.size(), 1u) << views.out;
  for (std::size_t v = 1; v < names.size(); ++v) {
    auto q = dpiflow({"query", names[v], "-w", wf, "--format", "csv"});
    EXPECT_EQ(q.code, 0) << names[v] << ": " << q.err;
    auto rows = csv_lines(q.out);
    if (rows.empty()) continue;
    const auto header = csv_split(rows[0]);
    std::vector<std::string> kept;  // each row without its cost columns
    for (std::size_t r = 1; r < rows.size(); ++r) {
      auto cells = csv_split(rows[r]);
      std::string k;
      for (std::size_t c = 0; c < header.size() && c < cells.size(); ++c)
        if (!is_cost_column(header[c])) k += cells[c] + ",";
      kept.push_back(k);
    }
    std::sort(kept.begin(), kept.end());
    auto& table = out[names[v]];
    for (const auto& row : kept) {
      auto cells = csv_split(row);
      std::size_t c = 0;
      for (const auto& h : header)
        if (!is_cost_column(h)) table[h].push_back(c < cells.size() ? cells[c++] : "");
    }
  }
  return out;
}

inline void expect_same_tables(const Tables& want, const Tables& got, const std::string& what) {
  ASSERT_EQ(want.size(), got.size()) << what;
  for (const auto& [view, cols] : want) {
    ASSERT_TRUE(got.count(view)) << what << ": view " << view << " missing";
    for (const auto& [col, cells] : cols) {
      ASSERT_TRUE(got.at(view).count(col)) << what << ": " << view << "." << col << " missing";
      EXPECT_EQ(cells, got.at(view).at(col)) << what << ": " << view << "." << col << " differs";
    }
  }
}

// The first data cell of an SQL query on the store ("" if none).
inline std::string sql_cell(const std::string& store, const std::string& query) {
  auto r = dpiflow({"sql", "--store", store, query, "--format", "csv"});
  EXPECT_EQ(r.code, 0) << r.err;
  auto l = csv_lines(r.out);
  return l.size() > 1 ? l[1] : "";
}

}  // namespace dpiflow::testing
