#pragma once
// A recording file read whole and its format detected (protocols::detect_codec): the one reading
// path of `mbemu decode` and `mbemu plot --water-column`. Not thread safe per object.

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "protocols/codec.hpp"

namespace mbemu::tools {

struct RecordingFile {
  std::vector<std::uint8_t> bytes;
  const protocols::Codec* codec = nullptr;  ///< the detected format; nullptr when none
};

/// Reads `path` and detects its format. Returns false with `error` set ("cannot read PATH", or
/// "PATH is not a KMALL, .all or s7k recording"). Never throws on the file's contents.
[[nodiscard]] bool read_recording_file(const std::filesystem::path& path, RecordingFile& out,
                                       std::string& error);

}  // namespace mbemu::tools
