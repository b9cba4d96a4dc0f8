#include "tools/recording_file.hpp"

#include <fstream>

namespace mbemu::tools {

bool read_recording_file(const std::filesystem::path& path, RecordingFile& out, std::string& error) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  const std::streamoff size = f ? static_cast<std::streamoff>(f.tellg()) : -1;
  out.bytes.resize(size > 0 ? static_cast<std::size_t>(size) : 0);
  if (size < 0 || !f.seekg(0) ||
      !f.read(reinterpret_cast<char*>(out.bytes.data()), static_cast<std::streamsize>(out.bytes.size()))) {
    error = "cannot read " + path.string();
    return false;
  }
  out.codec = protocols::detect_codec(out.bytes);
  if (out.codec == nullptr) {
    error = path.string() + " is not a KMALL, .all or s7k recording";
    return false;
  }
  return true;
}

}  // namespace mbemu::tools
