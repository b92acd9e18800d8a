// Three non-negative values below 2^21 packed into one integer that orders
// like the tuple: a cheap key for hashing and sorting coordinates and faces.
#pragma once

#include <cstdint>

namespace meshlm {

inline constexpr std::int64_t kPackLimit = std::int64_t{1} << 21;

inline std::uint64_t pack3(std::uint64_t a, std::uint64_t b, std::uint64_t c) { return (a << 42) | (b << 21) | c; }

inline int unpack3(std::uint64_t key, int slot) {
  return static_cast<int>((key >> (21 * (2 - slot))) & static_cast<std::uint64_t>(kPackLimit - 1));
}

}  // namespace meshlm
