#include "data/io/pmd_reader.hpp"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <vector>

#include "core/error.hpp"

namespace meshlm {

namespace {

// Little-endian reads with a bounds check on every one.
class Bytes {
 public:
  Bytes(std::string data, const std::string& path) : data_(std::move(data)), path_(path) {}
  template <typename T>
  T read() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  void skip(std::uint64_t n) {
    need(n);
    at_ += n;
  }
  void need(std::uint64_t n) const {
    MESHLM_CHECK(n <= data_.size() - at_, path_ << ": PMD ends early (needs " << n << " bytes at offset " << at_ << ")");
  }

 private:
  std::string data_;
  std::string path_;
  std::size_t at_ = 0;
};

}  // namespace

Mesh read_pmd(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  MESHLM_CHECK(in.good(), path << ": cannot open for reading");
  Bytes b(std::string(std::istreambuf_iterator<char>(in), {}), path);
  char magic[4];
  for (char& c : magic) c = b.read<char>();
  MESHLM_CHECK(std::memcmp(magic, "PSMD", 4) == 0, path << ": not a 0 A.D. PMD model (no PSMD magic)");
  const auto version = b.read<std::uint32_t>();
  MESHLM_CHECK(version == 3 || version == 4, path << ": PMD version " << version << " (reads 3 and 4)");
  b.read<std::uint32_t>();  // data size
  const auto vertices = b.read<std::uint32_t>();
  const std::uint32_t uv_sets = version >= 4 ? b.read<std::uint32_t>() : 1;
  MESHLM_CHECK(vertices < (1u << 24) && uv_sets < 64, path << ": implausible PMD counts (" << vertices << " vertices)");
  Mesh m;
  m.vertices.resize(vertices, 3);
  for (std::uint32_t v = 0; v < vertices; ++v) {
    for (int c = 0; c < 3; ++c) m.vertices(v, c) = b.read<float>();
    b.skip(3 * 4 + uv_sets * 2 * 4 + 4 + 4 * 4);  // normal, uv sets, 4 bone ids and 4 weights
  }
  const auto faces = b.read<std::uint32_t>();
  b.need(static_cast<std::uint64_t>(faces) * 6);
  m.faces.resize(faces, 3);
  for (std::uint32_t f = 0; f < faces; ++f)
    for (int c = 0; c < 3; ++c) {
      const auto i = b.read<std::uint16_t>();
      MESHLM_CHECK(i < vertices, path << ": face " << f << " refers to vertex " << i << " of " << vertices);
      m.faces(f, c) = i;
    }
  return m;
}

}  // namespace meshlm
