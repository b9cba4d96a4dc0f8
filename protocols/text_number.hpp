#pragma once
// Numbers read from the installation text of a datagram (KMALL #IIP, .all 'I'): the text is
// wire input, so a number parsed as double is converted to an unsigned field only when it fits
// (a double outside the target type's range, or NaN, makes the conversion undefined behaviour).

#include <cstdint>
#include <limits>

namespace mbemu::protocols {

/// `value` truncated to T when it is in [0, max of T]; otherwise `fallback` (NaN included).
template <typename T>
[[nodiscard]] constexpr T unsigned_in_range_or(double value, T fallback) noexcept {
  static_assert(std::numeric_limits<T>::is_integer && !std::numeric_limits<T>::is_signed);
  // max of T + 1 is a power of two, so exact as a double.
  constexpr double kLimit = static_cast<double>(std::numeric_limits<T>::max()) + 1.0;
  if (!(value >= 0.0 && value < kLimit)) return fallback;
  return static_cast<T>(value);
}

}  // namespace mbemu::protocols
