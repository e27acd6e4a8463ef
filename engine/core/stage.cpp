#include "engine/core/stage.hpp"

#include <cmath>

namespace dpiflow {

bool all_finite(const Json& doc) {
  switch (doc.type()) {
    case Json::value_t::number_float:
      return std::isfinite(doc.get<double>());
    case Json::value_t::array:
    case Json::value_t::object:
      for (const auto& v : doc)
        if (!all_finite(v)) return false;
      return true;
    default:
      return true;
  }
}

}  // namespace dpiflow

namespace dpiflow {
namespace {

// The default sink: rows as Json, as a stage would return them.
class MemoryRowWriter : public RowWriter {
 public:
  MemoryRowWriter(std::string table, std::vector<std::string> columns) : table_(std::move(table)) {
    rows_.columns = std::move(columns);
  }
  void write_row(std::span<const Cell> row) override {
    if (row.size() != rows_.columns.size())
      throw StageError("table " + table_ + ": a row of " + std::to_string(row.size()) + " cells, expected " +
                       std::to_string(rows_.columns.size()));
    Json r = Json::array();
    for (const Cell& c : row) {
      switch (c.kind) {
        case Cell::Kind::Null:
          r.push_back(nullptr);
          break;
        case Cell::Kind::Integer:
          r.push_back(c.i);
          break;
        case Cell::Kind::Real:
          if (!std::isfinite(c.d))
            throw StageError("table " + table_ + ", row " + std::to_string(n_) +
                             ": non-finite number (NaN or Inf)");
          r.push_back(c.d);
          break;
        case Cell::Kind::Text:
          r.push_back(std::string(c.s));
          break;
      }
    }
    rows_.data.push_back(std::move(r));
    ++n_;
  }
  std::int64_t rows() const override { return n_; }
  Rows take() { return std::move(rows_); }
  const std::vector<std::string>& columns() const { return rows_.columns; }

 private:
  std::string table_;
  Rows rows_;
  std::int64_t n_ = 0;
};

}  // namespace

struct StageContext::Memory {
  std::map<std::string, std::unique_ptr<MemoryRowWriter>> writers;
};

StageContext::StageContext() = default;
StageContext::~StageContext() = default;

RowWriter& StageContext::rows(const std::string& table, const std::vector<std::string>& columns) {
  if (!mem_) mem_ = std::make_unique<Memory>();
  auto& w = mem_->writers[table];
  if (!w) w = std::make_unique<MemoryRowWriter>(table, columns);
  if (w->columns() != columns) throw StageError("table " + table + " opened again with other columns");
  return *w;
}

std::map<std::string, Rows> StageContext::take_rows() {
  std::map<std::string, Rows> out;
  if (!mem_) return out;
  for (auto& [name, w] : mem_->writers) out.emplace(name, w->take());
  mem_.reset();
  return out;
}

}  // namespace dpiflow
