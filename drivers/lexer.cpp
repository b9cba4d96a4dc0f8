#include "drivers/lexer.hpp"

#include <algorithm>

#include "drivers/attitude_binary.hpp"

namespace mbemu::drivers {
namespace {

constexpr bool is_line_end(std::uint8_t b) noexcept { return b == '\r' || b == '\n'; }
constexpr bool is_printable(std::uint8_t b) noexcept { return b >= 0x20 && b <= 0x7e; }

}  // namespace

Lexer::Lexer(LexerOptions options) : options_(options) {
  if (options_.max_line_bytes < 16) options_.max_line_bytes = 16;
  buf_.reserve(std::max(options_.max_line_bytes, binary::kKmbMaxBytes) + 1);
  rescan_.reserve(2 * binary::kKmbMaxBytes + 2);
}

void Lexer::reset() noexcept {
  state_ = State::idle;
  buf_.clear();
  rescan_.clear();
  rescan_head_ = 0;
}

void Lexer::begin(State s, FrameKind k, std::uint8_t b, ArrivalStamp t) noexcept {
  state_ = s;
  kind_ = k;
  frame_t_ = t;
  buf_.clear();
  buf_.push_back(b);
}

bool Lexer::start(std::uint8_t b, ArrivalStamp t) noexcept {
  if ((b == '$' || b == '!') && options_.nmea) {
    begin(State::text, FrameKind::nmea, b, t);
  } else if (b == ':' && options_.tss1) {
    begin(State::text, FrameKind::tss1, b, t);
  } else if (b == '#' && options_.kmb) {
    begin(State::kmb, FrameKind::kmb, b, t);
  } else if (options_.em3000 && binary::em3000_status_byte(b)) {
    begin(State::em, FrameKind::em3000, b, t);
  } else if (!is_line_end(b)) {
    ++counters_.garbage_bytes;
  }
  return false;
}

void Lexer::reject() noexcept {
  ++counters_.rejected_binary;
  ++counters_.garbage_bytes;  // the candidate's first byte; the rest is scanned again
  rescan_.insert(rescan_.begin() + static_cast<std::ptrdiff_t>(rescan_head_), buf_.begin() + 1,
                 buf_.end());
  buf_.clear();
  state_ = State::idle;
}

bool Lexer::step(std::uint8_t b, ArrivalStamp t) noexcept {
  switch (state_) {
    case State::idle:
      return start(b, t);

    case State::text:
      if (is_line_end(b)) {
        state_ = State::idle;
        return true;
      }
      if ((b == '$' || b == '!') && options_.nmea) {
        // A new sentence starts before the old one ended: the old one is lost.
        ++counters_.interrupted;
        begin(State::text, FrameKind::nmea, b, t);
        return false;
      }
      if (!is_printable(b)) {
        // Corruption (or a binary frame on a text port): drop and look at this byte afresh.
        ++counters_.bad_chars;
        buf_.clear();
        state_ = State::idle;
        rescan_.insert(rescan_.begin() + static_cast<std::ptrdiff_t>(rescan_head_), b);
        return false;
      }
      if (buf_.size() >= options_.max_line_bytes) {
        ++counters_.oversize_lines;
        buf_.clear();
        state_ = State::discard;
        return false;
      }
      buf_.push_back(b);
      return false;

    case State::discard:
      if (is_line_end(b)) {
        state_ = State::idle;
      } else if ((b == '$' || b == '!') && options_.nmea) {
        begin(State::text, FrameKind::nmea, b, t);
      } else {
        ++counters_.garbage_bytes;
      }
      return false;

    case State::em:
      buf_.push_back(b);
      if (buf_.size() == 2 && b != binary::kEm3000Sync) {
        reject();
        return false;
      }
      if (buf_.size() == binary::kEm3000Bytes) {
        NavMessage m;
        if (binary::parse_em3000(buf_, m) != ParseStatus::ok) {
          reject();
          return false;
        }
        state_ = State::idle;
        return true;
      }
      return false;

    case State::kmb: {
      buf_.push_back(b);
      static constexpr std::string_view kMagic = "#KMB";
      const std::size_t n = buf_.size();
      if (n <= kMagic.size()) {
        if (static_cast<char>(b) != kMagic[n - 1]) reject();
        return false;
      }
      if (n == 6) {
        kmb_length_ = static_cast<std::size_t>(buf_[4]) | (static_cast<std::size_t>(buf_[5]) << 8);
        if (kmb_length_ < binary::kKmbBytes || kmb_length_ > binary::kKmbMaxBytes) reject();
        return false;
      }
      if (n == kmb_length_) {
        state_ = State::idle;
        return true;
      }
      return false;
    }
  }
  return false;
}

bool Lexer::end_of_input() noexcept {
  const State s = state_;
  state_ = State::idle;
  if (s == State::text && !buf_.empty()) return true;
  if (s == State::em || s == State::kmb) ++counters_.truncated_binary;
  buf_.clear();
  return false;
}

}  // namespace mbemu::drivers
