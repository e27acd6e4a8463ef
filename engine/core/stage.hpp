// What a stage declares and what it is given and returns. This header is the whole contract between the
// engine and the stages: a stage never sees SQLite, and the engine never sees physics.
//
// A stage is a pure function of its canonical parameters and its upstream results: same key, same result.
#pragma once
#include <concepts>
#include <cstdint>
#include <functional>
#include <initializer_list>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "engine/core/diagnostic.hpp"
#include "engine/core/json.hpp"

namespace dpiflow {

// ---- parameter schema -------------------------------------------------------------------------------------
enum class ParamType { Number, Integer, Bool, String, NumberList, StringList, Object };

struct ParamSpec {
  std::string path;  // dotted key path under `params`, e.g. "carrier.diameter"
  ParamType type = ParamType::Number;
  std::string unit;  // SI unit of the quantity ("m", "m/s", "rad", "J", "Pa", "kg/m^3", "m^3/s", ""=none)
  std::string display_unit;   // unit used in docs and messages ("um", "deg", "L/min"); "" = unit
  Json default_value;         // null = required
  std::optional<double> min;  // inclusive bounds, in SI
  std::optional<double> max;
  std::vector<std::string> choices;  // allowed values of a String (or each element of a StringList)
  std::string doc;                   // one line for `dpiflow stages` and docs/
};

// ---- typed result tables and the views over them ---------------------------------------------------------
enum class ColumnType { Real, Integer, Text };

struct ColumnSpec {
  std::string name;  // snake_case, unit suffix where the value has one: "t_s", "energy_j", "fpf_loaded"
  ColumnType type = ColumnType::Real;
  std::string doc;
};

struct TableSpec {
  std::string name;  // SQL table name, unique across stages, e.g. "impact_result"
  std::vector<ColumnSpec> columns;
  std::string doc;
};

// A view column taken from the task's own canonical parameters: json_extract(params, '$.<path>') * scale.
struct ViewParamColumn {
  std::string name;        // e.g. "velocity_m_s", "angle_deg", "carrier_diameter_um"
  std::string param_path;  // e.g. "velocity", "carrier.diameter"
  double scale = 1.0;      // SI -> view unit, e.g. 1e6 for m -> um, 180/pi for rad -> deg
};

// One user-facing view: `key` + parameter columns + every column of `table` (+ attempt cost columns).
struct ViewSpec {
  std::string
      name;  // stable public name: impact, fragment, impact_series, surface, surface_coef, collision, ...
  std::string table;  // a TableSpec name of the same stage
  std::vector<ViewParamColumn> params;
  bool cost_columns = false;  // add wall_s, cpu_s, peak_rss_mb of the attempt that produced the result
  std::string doc;
};

// ---- what a stage is given --------------------------------------------------------------------------------
// Rows of one typed table: column names (as declared) and an array of rows, each an array of cells.
// Engine use: rows a worker streamed to a spool file (StageContext::rows) travel as `file` (a row file,
// engine/core/row_file.hpp, holding `count` rows) with `data` empty; stages never see such a Rows.
struct Rows {
  Rows() = default;
  Rows(std::vector<std::string> cols, Json rows = Json::array())
      : columns(std::move(cols)), data(std::move(rows)) {}
  std::vector<std::string> columns;
  Json data = Json::array();
  std::string file;
  std::int64_t count = 0;
};

struct UpstreamInput {
  std::string name;   // the workflow task name ("impact", "surface"), or "<stage>" for a prerequisite
  std::string stage;  // stage name
  std::string key;
  Json params;  // canonical parameters of the upstream task
  Json labels;  // flat {"carrier.diameter": 1e-4, ...}: swept/grouped values that identify it
  Json result;  // its result document
  std::map<std::string, Rows> tables;  // its typed rows
  std::string artefact_dir;            // directory holding its artefacts ("" if none)
};

struct StageInput {
  std::string stage;
  std::string key;
  Json params;                          // canonical (defaults applied, SI units)
  std::vector<UpstreamInput> upstream;  // in the order of `needs` (prerequisite first)
  std::string work_dir;                 // scratch directory, private to this attempt
  std::string artefact_dir;             // files written here are kept with the result (moved into the store)
};

// ---- what a stage returns ---------------------------------------------------------------------------------
struct StageOutput {
  Json result = Json::object();        // small summary document; every number must be finite
  std::map<std::string, Rows> tables;  // rows for the stage's declared tables
  std::vector<std::string> warnings;   // recorded with the attempt
};

// A stage reports a problem it detected (out-of-range case, unstable run, bad upstream data) by throwing
// this; the task fails with the message, nothing is stored for it.
class StageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// One typed cell of a streamed row: null, an integer (bool: 0/1), a real or a text. A Text cell views the
// caller's string, which must outlive the append() call only.
struct Cell {
  enum class Kind : std::uint8_t { Null = 0, Integer = 1, Real = 2, Text = 3 };
  Kind kind = Kind::Null;
  std::int64_t i = 0;
  double d = 0;
  std::string_view s;

  Cell() = default;
  Cell(std::nullptr_t) {}
  template <std::integral T>
  Cell(T v) : kind(Kind::Integer), i(static_cast<std::int64_t>(v)) {}
  template <std::floating_point T>
  Cell(T v) : kind(Kind::Real), d(static_cast<double>(v)) {}
  Cell(const char* v) : kind(Kind::Text), s(v) {}
  Cell(std::string_view v) : kind(Kind::Text), s(v) {}
  Cell(const std::string& v) : kind(Kind::Text), s(v) {}
};

// Where a stage streams the rows of one declared table (StageContext::rows), one row at a time, each with
// one cell per column in the order given when it was opened. A row holding a NaN or Inf is refused
// (StageError), as in a returned table.
class RowWriter {
 public:
  virtual ~RowWriter() = default;
  virtual void write_row(std::span<const Cell> row) = 0;
  void append(std::initializer_list<Cell> row) { write_row(std::span<const Cell>(row.begin(), row.size())); }
  virtual std::int64_t rows() const = 0;  // appended so far
};

// Services the engine offers a running stage. Progress goes to the coordinator's live display.
class StageContext {
 public:
  StageContext();
  virtual ~StageContext();
  StageContext(const StageContext&) = delete;
  StageContext& operator=(const StageContext&) = delete;
  virtual void progress(double /*fraction 0..1*/, const std::string& /*note*/) {}
  virtual bool cancelled() const { return false; }
  // A sink for the rows of the declared table `table` with these columns: the rows are stored as if the
  // stage had returned them in StageOutput::tables, without the stage holding them all. A worker streams
  // them to a file in the attempt's spool directory (docs/running.md, "Spool"); this default keeps them in
  // memory. The same table again gives the same writer (StageError if the columns differ); a table is given
  // either here or in StageOutput::tables, not both.
  virtual RowWriter& rows(const std::string& table, const std::vector<std::string>& columns);
  // Engine use: the rows given to the default sink, moved out (as StageOutput::tables).
  std::map<std::string, Rows> take_rows();

 private:
  struct Memory;
  std::unique_ptr<Memory> mem_;
};

// ---- the declaration --------------------------------------------------------------------------------------
struct Prerequisite {
  std::string stage;                               // e.g. "coating"
  std::function<Json(const Json& params)> derive;  // canonical params of the prerequisite from ours
};

struct StageSpec {
  std::string name;
  std::string version;  // bump when results change; part of every key
  std::string doc;
  std::vector<ParamSpec> params;
  bool open_params = false;       // accept keys not in `params` (the `command` stage)
  Json presets = Json::object();  // named parameter sets, e.g. materials: {"lactose": {"density": 1590, ...}}
  std::vector<TableSpec> tables;
  std::vector<ViewSpec> views;
  std::optional<Prerequisite> prerequisite;

  // Optional: canonicalise free-form parts of the params (e.g. quantities with units inside an Object param,
  // such as a dem scene's particle list) after defaults and units, before hashing. Paths in Diagnostics are
  // relative to params ("particles[3].diameter").
  std::function<Json(const Json& params, std::vector<Diagnostic>& problems)> normalize;
  // Cross-parameter checks after normalisation; append a Diagnostic (path relative to params) per problem.
  std::function<void(const Json& params, std::vector<Diagnostic>& problems)> check;
  // Extra text folded into the version, computed from the params (the `command` stage hashes its program
  // file).
  std::function<std::string(const Json& params)> version_suffix;

  std::function<StageOutput(const StageInput&, StageContext&)> run;
};

// True if every number in the document is finite (the engine refuses results with NaN or Inf).
bool all_finite(const Json& doc);

}  // namespace dpiflow
