#include "engine/core/json_text.hpp"

#include <string_view>

// ---- JsonText ---------------------------------------------------------------------------------------------
namespace dpiflow {
namespace {

std::vector<std::pair<std::uint32_t, std::uint32_t>> split_commas(const std::string& t) {
  std::vector<std::pair<std::uint32_t, std::uint32_t>> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t c = t.find(',', start);
    const std::size_t end = c == std::string::npos ? t.size() : c;
    out.emplace_back(std::uint32_t(start), std::uint32_t(end - start));
    if (c == std::string::npos) return out;
    start = c + 1;
  }
}

void put_varint(std::string& out, std::uint32_t v) {
  while (v >= 0x80) {
    out += char((v & 0x7f) | 0x80);
    v >>= 7;
  }
  out += char(v);
}

std::uint32_t get_varint(const std::string& in, std::size_t& pos) {
  std::uint32_t v = 0;
  for (int shift = 0;; shift += 7) {
    const auto b = std::uint8_t(in[pos++]);
    v |= std::uint32_t(b & 0x7f) << shift;
    if (!(b & 0x80)) return v;
  }
}

}  // namespace

std::shared_ptr<const JsonText::Base> JsonText::make_base(std::string text) {
  auto b = std::make_shared<Base>();
  b->text = std::move(text);
  b->segments = split_commas(b->text);
  return b;
}

JsonText JsonText::against(const std::shared_ptr<const Base>& base, const std::string& text) {
  JsonText out;
  if (base && text.size() < (1u << 30)) {
    // Segment i of `text` is compared with segment i of the base; the differing ones are kept as
    // (index, length, bytes). Joining the segments with ',' gives the text back exactly.
    std::string delta;
    std::size_t i = 0, start = 0;
    const auto& segs = base->segments;
    for (;; ++i) {
      const std::size_t c = text.find(',', start);
      const std::size_t end = c == std::string::npos ? text.size() : c;
      if (i >= segs.size()) break;  // more segments than the base
      const std::string_view mine(text.data() + start, end - start);
      const std::string_view theirs(base->text.data() + segs[i].first, segs[i].second);
      if (mine != theirs) {
        put_varint(delta, std::uint32_t(i));
        put_varint(delta, std::uint32_t(mine.size()));
        delta.append(mine);
      }
      if (c == std::string::npos) {
        if (i + 1 == segs.size() && delta.size() < text.size()) {
          out.base_ = base;
          out.text_ = std::move(delta);
          out.text_.shrink_to_fit();
          return out;
        }
        break;
      }
      start = c + 1;
    }
  }
  out.text_ = text;  // another shape than the base: kept whole
  return out;
}

std::string JsonText::text() const {
  if (!base_) return text_;
  std::string out;
  out.reserve(base_->text.size() + text_.size());
  std::size_t pos = 0;
  std::uint32_t next = text_.empty() ? UINT32_MAX : get_varint(text_, pos);
  const auto& segs = base_->segments;
  for (std::uint32_t i = 0; i < segs.size(); ++i) {
    if (i) out += ',';
    if (i == next) {
      const std::uint32_t n = get_varint(text_, pos);
      out.append(text_, pos, n);
      pos += n;
      next = pos < text_.size() ? get_varint(text_, pos) : UINT32_MAX;
    } else {
      out.append(base_->text, segs[i].first, segs[i].second);
    }
  }
  return out;
}

}  // namespace dpiflow
