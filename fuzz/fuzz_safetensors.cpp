// Any byte string as a safetensors file: the header reader must return
// entries whose ranges lie inside the data, or throw meshlm::Error; never
// crash, never read out of bounds. The torch reader copies only those ranges.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "core/safetensors_header.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
  try {
    const meshlm::SafetensorsHeader h = meshlm::read_safetensors_header(in, size, "fuzz.safetensors");
    const std::string bytes = in.str();
    for (const auto& [name, e] : h.tensors) {
      // What read_safetensors copies: it must be inside the input.
      if (e.begin > e.end || e.end > h.data_size || size - h.data_size + e.end > size) __builtin_trap();
      volatile char sink = 0;
      for (std::uint64_t i = e.begin; i < e.end; ++i) sink ^= bytes[size - h.data_size + i];
    }
  } catch (const meshlm::Error&) {
  }
  return 0;
}
