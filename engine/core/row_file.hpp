// Row files: the typed rows of one table that a worker streams to its attempt's spool directory
// (StageContext::rows), read back by the coordinator in chunks when it ingests them (docs/running.md,
// "Spool and worker protocol"). Little-endian binary:
//   header   "DPFROWS1", u32 column count, per column u32 length + name bytes
//   rows     per cell: u8 kind (Cell::Kind: 0 null, 1 integer, 2 real, 3 text) + payload
//            (integer: i64; real: f64; text: u32 length + bytes)
//   trailer  "DPFEND01", u64 row count, u64 checksum of every byte before the trailer
// The trailer is written when the writer closes: a file cut short by a crash (no trailer) or changed after
// (checksum or count differs) is refused, never read as complete.
#pragma once
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/core/stage.hpp"

namespace dpiflow {

class RowFileError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A fast 64-bit checksum of a byte stream (four lanes of multiply-rotate over 8-byte words): catches
// truncation and flipped bytes; not a cryptographic hash.
class RowChecksum {
 public:
  RowChecksum();
  void update(const char* p, std::size_t n);
  std::uint64_t value() const;

 private:
  void block(const unsigned char* p);
  std::uint64_t h_[4];
  unsigned char pend_[32];
  std::size_t npend_ = 0;
  std::uint64_t total_ = 0;
};

// Writes a row file with buffered IO. Throws RowFileError on an IO error, StageError on a row that does not
// fit (wrong cell count, NaN or Inf). Without close() (a stage that threw) the file has no trailer.
class RowFileWriter : public RowWriter {
 public:
  RowFileWriter(std::string path, std::string table, std::vector<std::string> columns);
  ~RowFileWriter() override;
  RowFileWriter(const RowFileWriter&) = delete;
  RowFileWriter& operator=(const RowFileWriter&) = delete;
  void write_row(std::span<const Cell> row) override;
  std::int64_t rows() const override { return n_; }
  void close();  // flush and write the trailer
  const std::string& path() const { return path_; }
  const std::vector<std::string>& columns() const { return columns_; }

 private:
  void put(const void* p, std::size_t n) { buf_.append(static_cast<const char*>(p), n); }
  void flush();
  std::string path_, table_;
  std::vector<std::string> columns_;
  int fd_ = -1;
  std::string buf_;
  RowChecksum sum_;
  std::int64_t n_ = 0;
};

// Reads a row file one row at a time in bounded memory. The constructor checks the header and that a
// trailer is present; next() returns false at the end after checking the row count and the checksum.
// Throws RowFileError naming the file and what is wrong.
class RowFileReader {
 public:
  explicit RowFileReader(const std::string& path);
  ~RowFileReader();
  RowFileReader(const RowFileReader&) = delete;
  RowFileReader& operator=(const RowFileReader&) = delete;
  const std::vector<std::string>& columns() const { return columns_; }
  std::int64_t declared_rows() const { return declared_; }
  // The next row into `cells` (one per column); a Text cell views memory valid until the next call.
  bool next(std::vector<Cell>& cells);
  std::int64_t rows_read() const { return n_; }

 private:
  [[noreturn]] void fail(const std::string& why) const;
  void need(std::size_t n);  // at least n unread bytes in the buffer (before the trailer)
  template <class T>
  T get();
  std::string path_;
  int fd_ = -1;
  std::uint64_t body_end_ = 0;  // offset of the trailer
  std::uint64_t file_off_ = 0;  // bytes read from the file so far
  std::string buf_;
  std::size_t pos_ = 0;
  std::vector<std::string> columns_;
  std::vector<std::string> text_;  // per column, the text of the current row
  RowChecksum sum_;
  std::uint64_t want_sum_ = 0;
  std::int64_t declared_ = 0, n_ = 0;
  bool done_ = false;
};

// Reads the whole file (in bounded memory): "" if it holds `rows` rows of these columns and its checksum
// matches, else what is wrong.
std::string verify_row_file(const std::string& path, const std::vector<std::string>& columns,
                            std::int64_t rows);

}  // namespace dpiflow
