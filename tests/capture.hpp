#pragma once
// Runs a shell command for a test (an independent reader: MB-System, kmall.py, pyread7k) and
// returns its standard output; rc receives the exit status as pclose gives it (-1 when the
// command could not start).

#include <array>
#include <cstdio>
#include <string>

namespace mbemu::test {

inline std::string capture(const std::string& cmd, int& rc) {
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) {
    rc = -1;
    return out;
  }
  std::array<char, 4096> buf{};
  std::size_t n = 0;
  while ((n = std::fread(buf.data(), 1, buf.size(), p)) > 0) out.append(buf.data(), n);
  rc = ::pclose(p);
  return out;
}

}  // namespace mbemu::test
