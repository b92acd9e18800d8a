#include "data/prepare/asset_result.hpp"

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace meshlm {
namespace {

constexpr char kMagic[8] = {'M', 'L', 'W', 'O', 'R', 'K', '0', '2'};

template <typename T>
void put(std::ostream& out, const T& v) {
  out.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
void put_string(std::ostream& out, const std::string& s) {
  put<std::uint32_t>(out, static_cast<std::uint32_t>(s.size()));
  out.write(s.data(), static_cast<std::streamsize>(s.size()));
}

class Input {
 public:
  explicit Input(const std::string& path) : in_(path, std::ios::binary) {}
  bool ok() const { return static_cast<bool>(in_); }
  template <typename T>
  bool get(T* v) {
    return static_cast<bool>(in_.read(reinterpret_cast<char*>(v), sizeof(T)));
  }
  bool get_string(std::string* s, std::uint32_t limit = 1u << 20) {
    std::uint32_t n = 0;
    if (!get(&n) || n > limit) return false;
    s->resize(n);
    return static_cast<bool>(in_.read(s->data(), n));
  }
  bool get_bytes(void* data, std::size_t n) { return static_cast<bool>(in_.read(static_cast<char*>(data), static_cast<std::streamsize>(n))); }

 private:
  std::ifstream in_;
};

}  // namespace

void write_asset_result(const std::string& path, const AssetResult& r) {
  write_file_atomically(path, [&](std::ostream& out) {
    out.write(kMagic, 8);
    put_string(out, r.uid);
    put_string(out, r.source);
    put<std::uint8_t>(out, r.kept ? 1 : 0);
    put_string(out, r.reason);
    put_string(out, r.detail);
    put<float>(out, r.sdf_chamfer);
    put<std::uint8_t>(out, r.sdf_checked ? 1 : 0);
    if (r.kept) {
      put<std::uint32_t>(out, static_cast<std::uint32_t>(r.mesh.vertices.rows()));
      put<std::uint32_t>(out, static_cast<std::uint32_t>(r.mesh.faces.rows()));
      put<std::uint32_t>(out, static_cast<std::uint32_t>(r.points.rows()));
      out.write(reinterpret_cast<const char*>(r.mesh.vertices.data()), static_cast<std::streamsize>(r.mesh.vertices.size() * sizeof(double)));
      out.write(reinterpret_cast<const char*>(r.mesh.faces.data()), static_cast<std::streamsize>(r.mesh.faces.size() * sizeof(int)));
      out.write(reinterpret_cast<const char*>(r.points.data()), static_cast<std::streamsize>(r.points.size() * sizeof(float)));
      const OccupancySamples& o = r.occupancy;
      put<std::uint32_t>(out, static_cast<std::uint32_t>(o.points.rows()));
      out.write(reinterpret_cast<const char*>(o.points.data()), static_cast<std::streamsize>(o.points.size() * sizeof(float)));
      out.write(reinterpret_cast<const char*>(o.labels.data()), static_cast<std::streamsize>(o.labels.size()));
    }
  });
}

bool read_asset_result(const std::string& path, AssetResult* r) {
  Input in(path);
  if (!in.ok()) return false;
  char magic[8];
  if (!in.get_bytes(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) return false;
  AssetResult out;
  std::uint8_t kept = 0, checked = 0;
  if (!in.get_string(&out.uid) || !in.get_string(&out.source) || !in.get(&kept) || !in.get_string(&out.reason) ||
      !in.get_string(&out.detail) || !in.get(&out.sdf_chamfer) || !in.get(&checked))
    return false;
  out.kept = kept != 0;
  out.sdf_checked = checked != 0;
  if (out.kept) {
    std::uint32_t nv = 0, nf = 0, np = 0;
    if (!in.get(&nv) || !in.get(&nf) || !in.get(&np) || nv > (1u << 24) || nf > (1u << 24) || np > (1u << 24)) return false;
    out.mesh.vertices.resize(nv, 3);
    out.mesh.faces.resize(nf, 3);
    out.points.resize(np, 6);
    if (!in.get_bytes(out.mesh.vertices.data(), out.mesh.vertices.size() * sizeof(double)) ||
        !in.get_bytes(out.mesh.faces.data(), out.mesh.faces.size() * sizeof(int)) ||
        !in.get_bytes(out.points.data(), out.points.size() * sizeof(float)))
      return false;
    std::uint32_t nq = 0;
    if (!in.get(&nq) || nq > (1u << 24)) return false;
    out.occupancy.points.resize(nq, 3);
    out.occupancy.labels.resize(nq);
    if (!in.get_bytes(out.occupancy.points.data(), out.occupancy.points.size() * sizeof(float)) ||
        !in.get_bytes(out.occupancy.labels.data(), nq))
      return false;
    if (nf > 0 && (out.mesh.faces.minCoeff() < 0 || out.mesh.faces.maxCoeff() >= static_cast<int>(nv))) return false;
  }
  *r = std::move(out);
  return true;
}

}  // namespace meshlm
