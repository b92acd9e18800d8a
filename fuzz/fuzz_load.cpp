// Any byte string as an OBJ, OFF, PLY or STL file: load_quantized must return
// a mesh or throw meshlm::Error, never crash or read out of bounds.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "data/error.hpp"
#include "data/load_quantized.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".obj", ".off", ".ply", ".stl"};
  const std::string path = "/tmp/meshlm-fuzz-" + std::to_string(getpid()) + kExt[data[0] % 4];
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data + 1), static_cast<std::streamsize>(size - 1));
  }
  try {
    meshlm::load_quantized(path, 128);
  } catch (const meshlm::Error&) {
  }
  return 0;
}
