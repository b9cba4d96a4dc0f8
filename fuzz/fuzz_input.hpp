#pragma once
// What every fuzz target (fuzz/targets/*.cpp) shares: the libFuzzer entry point's declaration, an
// invariant check, and views of the input bytes. A broken invariant aborts: libFuzzer reports it
// as a crash and keeps the input; the CTest replay (fuzz/replay_main.cpp) fails on it.

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

/// The entry point each target defines: one input, no state kept between calls.
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

/// Aborts with the condition's text when an invariant does not hold (never compiled out).
#define MBEMU_FUZZ_REQUIRE(cond)                                                               \
  do {                                                                                         \
    if (!(cond)) {                                                                             \
      std::fprintf(stderr, "fuzz invariant broken: %s (%s:%d)\n", #cond, __FILE__, __LINE__);  \
      std::abort();                                                                            \
    }                                                                                          \
  } while (false)

namespace mbemu::fuzz {

/// The input as bytes.
[[nodiscard]] inline std::span<const std::uint8_t> bytes_of(const std::uint8_t* data,
                                                            std::size_t size) noexcept {
  return {data, size};
}

/// The input as text (any bytes, NUL included).
[[nodiscard]] inline std::string_view text_of(const std::uint8_t* data, std::size_t size) noexcept {
  return {reinterpret_cast<const char*>(data), size};
}

}  // namespace mbemu::fuzz
