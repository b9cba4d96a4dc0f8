#include "protocols/codec.hpp"

namespace mbemu::protocols {

std::string_view format_name(Format f) noexcept {
  switch (f) {
    case Format::kmall: return "kmall";
    case Format::all: return "all";
    case Format::s7k: return "s7k";
  }
  return "unknown";
}

std::string_view status_name(DecodeStatus s) noexcept {
  switch (s) {
    case DecodeStatus::ok: return "ok";
    case DecodeStatus::truncated: return "truncated";
    case DecodeStatus::bad_length: return "bad_length";
    case DecodeStatus::bad_trailer: return "bad_trailer";
    case DecodeStatus::bad_checksum: return "bad_checksum";
    case DecodeStatus::bad_sync: return "bad_sync";
    case DecodeStatus::bad_partition: return "bad_partition";
    case DecodeStatus::bad_field: return "bad_field";
    case DecodeStatus::unsupported: return "unsupported";
  }
  return "unknown";
}

}  // namespace mbemu::protocols
