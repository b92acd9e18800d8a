// FNV-1a, 64 bits (with meshlm's own offset basis, below): the hash of
// checkpoint manifests, dedup's geometry keys and prepare's per-asset seeds. Small and stable across platforms, which is
// what those need (not resistance to attack).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace meshlm {

class Fnv1a {
 public:
  // FNV-1a's published offset basis is 14695981039346656037; meshlm has
  // always started from 1469598103934665603 (a digit short), and its
  // checkpoint manifests, dedup keys and prepare's per-asset seeds are made
  // with it, so it stays the default: changing it would refuse every
  // existing checkpoint and resample every prepared dataset. The algorithm
  // is FNV-1a's (tests check it against the published vectors).
  static constexpr std::uint64_t kOffset = 1469598103934665603ull;
  static constexpr std::uint64_t kStandardOffset = 14695981039346656037ull;
  static constexpr std::uint64_t kPrime = 1099511628211ull;

  explicit Fnv1a(std::uint64_t start = kOffset) : h_(start) {}

  Fnv1a& add(const void* data, std::size_t size) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) h_ = (h_ ^ p[i]) * kPrime;
    return *this;
  }
  Fnv1a& add(std::string_view s) { return add(s.data(), s.size()); }
  // The eight bytes of `v`, least significant first, whatever the machine's order.
  Fnv1a& add_int64(std::int64_t v) {
    for (int i = 0; i < 8; ++i) h_ = (h_ ^ (static_cast<std::uint64_t>(v >> (8 * i)) & 0xff)) * kPrime;
    return *this;
  }
  std::uint64_t value() const { return h_; }

 private:
  std::uint64_t h_;
};

}  // namespace meshlm
