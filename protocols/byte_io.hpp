#pragma once
// Little-endian byte writing and bounds-checked reading over byte spans, shared by every codec.
// ByteReader never reads past its span: a read past the end returns 0 and clears ok(), so a
// decoder checks ok() once after a block of reads. Neither class is thread safe.

#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace mbemu::protocols {

static_assert(std::endian::native == std::endian::little, "mbemu codecs assume a little-endian host");

/// Appends little-endian values to a byte vector (reused between datagrams: clear() keeps capacity).
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::uint8_t>& out) : out_(out) {}
  template <typename T>
  void put(T v) {
    static_assert(std::is_arithmetic_v<T> || std::is_enum_v<T>);
    const std::size_t n = out_.size();
    out_.resize(n + sizeof(T));
    std::memcpy(out_.data() + n, &v, sizeof(T));
  }
  /// Overwrites a value already written at byte offset `at` (lengths, checksums).
  template <typename T>
  void put_at(std::size_t at, T v) {
    std::memcpy(out_.data() + at, &v, sizeof(T));
  }
  void bytes(std::span<const std::uint8_t> b) { out_.insert(out_.end(), b.begin(), b.end()); }
  void text(std::string_view s) { out_.insert(out_.end(), s.begin(), s.end()); }
  /// A fixed-size text field: s truncated or zero-padded to n bytes.
  void fixed_text(std::string_view s, std::size_t n) {
    const std::size_t k = s.size() < n ? s.size() : n;
    out_.insert(out_.end(), s.begin(), s.begin() + static_cast<std::ptrdiff_t>(k));
    out_.insert(out_.end(), n - k, 0);
  }
  void zeros(std::size_t n) { out_.insert(out_.end(), n, 0); }
  /// Pads with zero bytes until size() - from is a multiple of `align`.
  void pad_to(std::size_t from, std::size_t align) {
    while ((out_.size() - from) % align != 0) out_.push_back(0);
  }
  [[nodiscard]] std::size_t size() const noexcept { return out_.size(); }
  [[nodiscard]] std::vector<std::uint8_t>& buffer() noexcept { return out_; }

 private:
  std::vector<std::uint8_t>& out_;
};

/// Reads little-endian values from a span with bounds checks (see the file comment).
class ByteReader {
 public:
  explicit ByteReader(std::span<const std::uint8_t> in, std::size_t offset = 0) noexcept
      : in_(in), pos_(offset), ok_(offset <= in.size()) {}
  template <typename T>
  [[nodiscard]] T get() noexcept {
    static_assert(std::is_arithmetic_v<T>);
    T v{};
    if (ok_ && in_.size() - pos_ >= sizeof(T)) {
      std::memcpy(&v, in_.data() + pos_, sizeof(T));
      pos_ += sizeof(T);
    } else {
      ok_ = false;
    }
    return v;
  }
  /// A value at an absolute offset, without moving.
  template <typename T>
  [[nodiscard]] T peek_at(std::size_t at) noexcept {
    T v{};
    if (at <= in_.size() && in_.size() - at >= sizeof(T)) {
      std::memcpy(&v, in_.data() + at, sizeof(T));
    } else {
      ok_ = false;
    }
    return v;
  }
  void skip(std::size_t n) noexcept {
    if (ok_ && in_.size() - pos_ >= n) pos_ += n; else ok_ = false;
  }
  void seek(std::size_t at) noexcept {
    if (at <= in_.size()) pos_ = at; else ok_ = false;
  }
  /// n bytes as a sub-span (empty and !ok() when fewer remain).
  [[nodiscard]] std::span<const std::uint8_t> bytes(std::size_t n) noexcept {
    if (ok_ && in_.size() - pos_ >= n) {
      auto s = in_.subspan(pos_, n);
      pos_ += n;
      return s;
    }
    ok_ = false;
    return {};
  }
  /// n bytes as text, stopping at the first NUL.
  [[nodiscard]] std::string text(std::size_t n) {
    auto b = bytes(n);
    std::string s(b.begin(), b.end());
    if (auto z = s.find('\0'); z != std::string::npos) s.resize(z);
    return s;
  }
  [[nodiscard]] bool ok() const noexcept { return ok_; }
  [[nodiscard]] std::size_t pos() const noexcept { return pos_; }
  [[nodiscard]] std::size_t remaining() const noexcept { return ok_ ? in_.size() - pos_ : 0; }
  [[nodiscard]] std::span<const std::uint8_t> data() const noexcept { return in_; }

 private:
  std::span<const std::uint8_t> in_;
  std::size_t pos_ = 0;
  bool ok_ = true;
};

}  // namespace mbemu::protocols
