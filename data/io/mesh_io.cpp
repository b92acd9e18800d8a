#include "data/io/mesh_io.hpp"

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "data/io/assimp_reader.hpp"
#include "data/io/gltf_reader.hpp"
#include "data/io/pmd_reader.hpp"
#include "data/io/text_mesh_readers.hpp"
#include "data/mesh/merge_vertices.hpp"

namespace meshlm {
namespace {

struct DoubleTraits : public OpenMesh::DefaultTraits {
  typedef OpenMesh::Vec3d Point;
};
using OmMesh = OpenMesh::TriMesh_ArrayKernelT<DoubleTraits>;

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// OpenMesh reports through global streams, and its reader registry is a
// singleton that is not safe to initialise from two threads at once.
std::mutex& openmesh_mutex() {
  static std::mutex m;
  return m;
}

void silence_openmesh() {
  static std::once_flag once;
  std::call_once(once, [] {
    omerr().disable();
    omlog().disable();
    omout().disable();
  });
}

Mesh read_with_openmesh(const std::string& path) {
  silence_openmesh();
  OmMesh om;
  bool ok;
  {
    std::lock_guard<std::mutex> lock(openmesh_mutex());
    OpenMesh::IO::Options options;
    ok = OpenMesh::IO::read_mesh(om, path, options);
  }
  MESHLM_CHECK(ok, path << ": not a readable mesh (corrupt, truncated or unsupported content)");
  Mesh raw;
  raw.vertices.resize(static_cast<Eigen::Index>(om.n_vertices()), 3);
  for (auto vh : om.vertices()) {
    const auto& p = om.point(vh);
    for (int c = 0; c < 3; ++c) raw.vertices(vh.idx(), c) = p[c];
  }
  raw.faces.resize(static_cast<Eigen::Index>(om.n_faces()), 3);
  for (auto fh : om.faces()) {
    int c = 0;
    for (auto vh : om.fv_range(fh)) {
      MESHLM_CHECK(c < 3, path << ": face " << fh.idx() << " is not a triangle");
      raw.faces(fh.idx(), c++) = vh.idx();
    }
  }
  return raw;
}

}  // namespace

const std::vector<MeshFormat>& mesh_formats() {
  static const std::vector<MeshFormat> formats = [] {
    std::vector<MeshFormat> f = {{".obj", "meshlm (OBJ)", read_obj},     {".off", "meshlm (OFF)", read_off},
                                 {".glb", "tinygltf", read_gltf},        {".gltf", "tinygltf", read_gltf},
                                 {".ply", "OpenMesh", read_with_openmesh}, {".stl", "OpenMesh", read_with_openmesh},
                                 {".pmd", "meshlm (0 A.D. PMD)", read_pmd}};
    for (const auto& e : assimp_extensions()) f.push_back({e, "Assimp", read_with_assimp});
    return f;
  }();
  return formats;
}

namespace {

const MeshFormat* format_of(const std::string& path) {
  const std::string ext = lower_extension(path);
  const auto& f = mesh_formats();
  const auto it = std::find_if(f.begin(), f.end(), [&](const MeshFormat& m) { return m.extension == ext; });
  return it == f.end() ? nullptr : &*it;
}

}  // namespace

bool is_mesh_file(const std::string& path) { return format_of(path) != nullptr; }

Mesh load_mesh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  MESHLM_CHECK(fs::exists(path, ec), path << ": no such file");
  MESHLM_CHECK(fs::is_regular_file(path, ec), path << ": not a regular file");
  const MeshFormat* format = format_of(path);
  if (!format) {
    std::string known;
    for (const auto& f : mesh_formats()) known += (known.empty() ? "" : " ") + f.extension;
    MESHLM_FAIL(path << ": unsupported extension '" << lower_extension(path) << "' (meshlm reads " << known << ")");
  }
  MESHLM_CHECK(fs::file_size(path, ec) > 0, path << ": file is empty");
  {
    std::ifstream probe(path, std::ios::binary);
    MESHLM_CHECK(probe.good(), path << ": cannot open for reading");
  }

  Mesh raw = format->read(path);
  MESHLM_CHECK(raw.faces.rows() > 0, path << ": no faces");
  for (Eigen::Index i = 0; i < raw.vertices.rows(); ++i)
    MESHLM_CHECK(raw.vertices.row(i).allFinite(), path << ": vertex " << i + 1 << " has a non-finite coordinate");
  // Matches trimesh's load-time merge; it also undoes OpenMesh's habit of
  // storing faces at non-manifold ("complex") edges over duplicated vertices.
  return drop_unreferenced_vertices(merge_close_vertices(raw, 8));
}

void write_obj(const std::string& path, const Mesh& mesh) {
  write_file_atomically(path, [&](std::ostream& out) {
    out.precision(9);
    for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i)
      out << "v " << mesh.vertices(i, 0) << ' ' << mesh.vertices(i, 1) << ' ' << mesh.vertices(i, 2) << '\n';
    for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
      out << "f " << mesh.faces(f, 0) + 1 << ' ' << mesh.faces(f, 1) + 1 << ' ' << mesh.faces(f, 2) + 1 << '\n';
  });
}

void write_ply(const std::string& path, const Mesh& mesh) {
  write_file_atomically(path, [&](std::ostream& out) {
    out.precision(9);
    out << "ply\nformat ascii 1.0\nelement vertex " << mesh.vertices.rows()
        << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << mesh.faces.rows()
        << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (Eigen::Index i = 0; i < mesh.vertices.rows(); ++i)
      out << mesh.vertices(i, 0) << ' ' << mesh.vertices(i, 1) << ' ' << mesh.vertices(i, 2) << '\n';
    for (Eigen::Index f = 0; f < mesh.faces.rows(); ++f)
      out << "3 " << mesh.faces(f, 0) << ' ' << mesh.faces(f, 1) << ' ' << mesh.faces(f, 2) << '\n';
  });
}

void write_mesh(const std::string& path, const Mesh& mesh) {
  const std::string ext = lower_extension(path);
  if (ext == ".obj") return write_obj(path, mesh);
  if (ext == ".ply") return write_ply(path, mesh);
  MESHLM_FAIL(path << ": can write .obj or .ply, not '" << ext << "'");
}

}  // namespace meshlm
