// Any byte string as a mesh file of one of meshlm's own formats (OBJ, OFF,
// PLY, STL) or one read through Assimp (Collada, 3DS, FBX, AC3D, MD3, B3D,
// ASE, X): load_quantized must return a mesh or throw meshlm::Error, never
// crash or read out of bounds. The first byte picks the extension.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "core/error.hpp"
#include "data/io/load_quantized.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  static const char* kExt[] = {".obj", ".off", ".ply", ".stl", ".dae", ".3ds", ".fbx", ".ac", ".md3", ".b3d", ".ase", ".x"};
  constexpr std::size_t kCount = sizeof(kExt) / sizeof(kExt[0]);
  const std::string path = "/tmp/meshlm-fuzz-" + std::to_string(getpid()) + kExt[data[0] % kCount];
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
