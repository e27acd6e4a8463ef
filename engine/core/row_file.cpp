#include "engine/core/row_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cmath>
#include <cstring>

namespace dpiflow {
namespace {

static_assert(std::endian::native == std::endian::little, "row files are little-endian");

constexpr char kMagic[8] = {'D', 'P', 'F', 'R', 'O', 'W', 'S', '1'};
constexpr char kEnd[8] = {'D', 'P', 'F', 'E', 'N', 'D', '0', '1'};
constexpr std::size_t kTrailer = 24;
constexpr std::size_t kChunk = 1 << 20;
constexpr std::uint64_t kP1 = 0x9E3779B185EBCA87ull, kP2 = 0xC2B2AE3D27D4EB4Full;

std::uint64_t load64(const unsigned char* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}

std::uint64_t mix(std::uint64_t h) {
  h ^= h >> 33;
  h *= kP2;
  h ^= h >> 29;
  h *= kP1;
  h ^= h >> 32;
  return h;
}

std::string errno_text() {
  return std::strerror(errno);
}

}  // namespace

// ---- checksum ---------------------------------------------------------------------------------------------
RowChecksum::RowChecksum() : h_{kP1, kP2, kP1 ^ kP2, kP1 + kP2}, pend_{} {}

void RowChecksum::block(const unsigned char* p) {
  for (int i = 0; i < 4; ++i) h_[i] = std::rotl(h_[i] ^ (load64(p + 8 * i) * kP1), 31) * kP2;
}

void RowChecksum::update(const char* data, std::size_t n) {
  auto p = reinterpret_cast<const unsigned char*>(data);
  total_ += n;
  if (npend_ > 0) {
    const std::size_t k = std::min(n, 32 - npend_);
    std::memcpy(pend_ + npend_, p, k);
    npend_ += k;
    p += k;
    n -= k;
    if (npend_ < 32) return;
    block(pend_);
    npend_ = 0;
  }
  for (; n >= 32; p += 32, n -= 32) block(p);
  std::memcpy(pend_, p, n);
  npend_ = n;
}

std::uint64_t RowChecksum::value() const {
  std::uint64_t h = total_ * kP1;
  for (int i = 0; i < 4; ++i) h = mix(h ^ h_[i]) + std::uint64_t(i);
  for (std::size_t i = 0; i < npend_; ++i) h = (h ^ pend_[i]) * kP2;
  return mix(h);
}

// ---- writer -----------------------------------------------------------------------------------------------
RowFileWriter::RowFileWriter(std::string path, std::string table, std::vector<std::string> columns)
    : path_(std::move(path)), table_(std::move(table)), columns_(std::move(columns)) {
  fd_ = ::open(path_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw RowFileError("cannot create row file " + path_ + ": " + errno_text());
  buf_.reserve(kChunk + 4096);
  put(kMagic, 8);
  const auto nc = std::uint32_t(columns_.size());
  put(&nc, 4);
  for (const auto& c : columns_) {
    const auto len = std::uint32_t(c.size());
    put(&len, 4);
    put(c.data(), c.size());
  }
}

RowFileWriter::~RowFileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void RowFileWriter::write_row(std::span<const Cell> row) {
  if (fd_ < 0) throw RowFileError("row file " + path_ + " is closed");
  if (row.size() != columns_.size())
    throw StageError("table " + table_ + ": a row of " + std::to_string(row.size()) + " cells, expected " +
                     std::to_string(columns_.size()));
  for (const Cell& c : row) {
    const auto kind = static_cast<std::uint8_t>(c.kind);
    put(&kind, 1);
    switch (c.kind) {
      case Cell::Kind::Null:
        break;
      case Cell::Kind::Integer:
        put(&c.i, 8);
        break;
      case Cell::Kind::Real:
        if (!std::isfinite(c.d))
          throw StageError("table " + table_ + ", row " + std::to_string(n_) +
                           ": non-finite number (NaN or Inf)");
        put(&c.d, 8);
        break;
      case Cell::Kind::Text: {
        const auto len = std::uint32_t(c.s.size());
        put(&len, 4);
        put(c.s.data(), c.s.size());
        break;
      }
    }
  }
  ++n_;
  if (buf_.size() >= kChunk) flush();
}

void RowFileWriter::flush() {
  sum_.update(buf_.data(), buf_.size());
  const char* p = buf_.data();
  std::size_t n = buf_.size();
  while (n > 0) {
    const ssize_t w = ::write(fd_, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw RowFileError("cannot write row file " + path_ + ": " + errno_text());
    }
    p += w;
    n -= std::size_t(w);
  }
  buf_.clear();
}

void RowFileWriter::close() {
  if (fd_ < 0) return;
  flush();
  put(kEnd, 8);
  const auto n = std::uint64_t(n_);
  put(&n, 8);
  const std::uint64_t s = sum_.value();
  put(&s, 8);
  // The trailer is not part of the checksum: written without updating it.
  const char* p = buf_.data();
  std::size_t left = buf_.size();
  while (left > 0) {
    const ssize_t w = ::write(fd_, p, left);
    if (w < 0) {
      if (errno == EINTR) continue;
      throw RowFileError("cannot write row file " + path_ + ": " + errno_text());
    }
    p += w;
    left -= std::size_t(w);
  }
  buf_.clear();
  if (::close(fd_) != 0) {
    fd_ = -1;
    throw RowFileError("cannot close row file " + path_ + ": " + errno_text());
  }
  fd_ = -1;
}

// ---- reader -----------------------------------------------------------------------------------------------
RowFileReader::RowFileReader(const std::string& path) : path_(path) {
  fd_ = ::open(path_.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) fail("cannot open: " + errno_text());
  struct stat st {};
  if (::fstat(fd_, &st) != 0) fail("cannot stat: " + errno_text());
  const auto size = std::uint64_t(st.st_size);
  if (size < 12 + kTrailer) fail("too short (" + std::to_string(size) + " bytes): cut short");
  char t[kTrailer];
  if (::pread(fd_, t, kTrailer, off_t(size - kTrailer)) != ssize_t(kTrailer)) fail("cannot read the trailer");
  if (std::memcmp(t, kEnd, 8) != 0) fail("no trailer: cut short (the writer did not finish)");
  std::uint64_t n;
  std::memcpy(&n, t + 8, 8);
  std::memcpy(&want_sum_, t + 16, 8);
  declared_ = std::int64_t(n);
  body_end_ = size - kTrailer;
  buf_.reserve(kChunk + 4096);
  need(12);
  if (std::memcmp(buf_.data() + pos_, kMagic, 8) != 0) fail("not a dpiflow row file");
  pos_ += 8;
  const auto nc = get<std::uint32_t>();
  if (nc > 4096) fail("implausible column count " + std::to_string(nc));
  for (std::uint32_t i = 0; i < nc; ++i) {
    const auto len = get<std::uint32_t>();
    need(len);
    columns_.emplace_back(buf_.data() + pos_, len);
    pos_ += len;
  }
  text_.resize(nc);
}

RowFileReader::~RowFileReader() {
  if (fd_ >= 0) ::close(fd_);
}

void RowFileReader::fail(const std::string& why) const {
  throw RowFileError("row file " + path_ + ": " + why);
}

void RowFileReader::need(std::size_t n) {
  if (buf_.size() - pos_ >= n) return;
  buf_.erase(0, pos_);
  pos_ = 0;
  while (buf_.size() < n) {
    if (file_off_ >= body_end_) fail("truncated after row " + std::to_string(n_));
    const std::size_t want = std::size_t(std::min<std::uint64_t>(kChunk, body_end_ - file_off_));
    const std::size_t old = buf_.size();
    buf_.resize(old + want);
    const ssize_t r = ::pread(fd_, buf_.data() + old, want, off_t(file_off_));
    if (r < 0 && errno == EINTR) {
      buf_.resize(old);
      continue;
    }
    if (r <= 0) fail("cannot read: " + (r < 0 ? errno_text() : std::string("unexpected end")));
    buf_.resize(old + std::size_t(r));
    sum_.update(buf_.data() + old, std::size_t(r));
    file_off_ += std::uint64_t(r);
  }
}

template <class T>
T RowFileReader::get() {
  need(sizeof(T));
  T v;
  std::memcpy(&v, buf_.data() + pos_, sizeof(T));
  pos_ += sizeof(T);
  return v;
}

bool RowFileReader::next(std::vector<Cell>& cells) {
  if (done_) return false;
  if (pos_ == buf_.size() && file_off_ == body_end_) {
    done_ = true;
    if (n_ != declared_)
      fail("holds " + std::to_string(n_) + " rows, its trailer says " + std::to_string(declared_));
    if (sum_.value() != want_sum_) fail("checksum mismatch: the file was changed or damaged");
    return false;
  }
  const std::size_t nc = columns_.size();
  cells.resize(nc);
  for (std::size_t c = 0; c < nc; ++c) {
    const auto kind = get<std::uint8_t>();
    Cell& x = cells[c];
    switch (kind) {
      case 0:
        x = Cell();
        break;
      case 1:
        x = Cell(get<std::int64_t>());
        break;
      case 2:
        x = Cell(get<double>());
        break;
      case 3: {
        const auto len = get<std::uint32_t>();
        need(len);
        text_[c].assign(buf_.data() + pos_, len);
        pos_ += len;
        x = Cell(std::string_view(text_[c]));
        break;
      }
      default:
        fail("row " + std::to_string(n_) + ", column " + columns_[c] + ": bad cell kind " +
             std::to_string(int(kind)));
    }
  }
  ++n_;
  return true;
}

std::string verify_row_file(const std::string& path, const std::vector<std::string>& columns,
                            std::int64_t rows) {
  try {
    RowFileReader r(path);
    if (r.columns() != columns) return "row file " + path + ": its columns are not the ones in the result";
    if (r.declared_rows() != rows)
      return "row file " + path + ": " + std::to_string(r.declared_rows()) + " rows, the result says " +
             std::to_string(rows);
    std::vector<Cell> cells;
    while (r.next(cells)) {
    }
    return "";
  } catch (const RowFileError& e) {
    return e.what();
  }
}

}  // namespace dpiflow
