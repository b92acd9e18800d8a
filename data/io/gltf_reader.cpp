#define TINYGLTF_IMPLEMENTATION
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#include "data/io/gltf_reader.hpp"

#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <functional>
#include <vector>

#include "core/error.hpp"

namespace meshlm {
namespace {

// Images are not needed for geometry: accept them without decoding.
bool skip_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*, int, void*) {
  return true;
}

Eigen::Matrix4d node_matrix(const tinygltf::Node& node) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  if (node.matrix.size() == 16) {
    for (int c = 0; c < 4; ++c)
      for (int r = 0; r < 4; ++r) m(r, c) = node.matrix[c * 4 + r];  // column-major
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (node.translation.size() == 3) t.translate(Eigen::Vector3d(node.translation[0], node.translation[1], node.translation[2]));
  if (node.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(node.rotation[3], node.rotation[0], node.rotation[1], node.rotation[2]).normalized());
  if (node.scale.size() == 3) t.scale(Eigen::Vector3d(node.scale[0], node.scale[1], node.scale[2]));
  return t.matrix();
}

// Reads accessor element i, component c, as double; checks every bound.
class AccessorView {
 public:
  AccessorView(const tinygltf::Model& model, int index, const std::string& path) {
    MESHLM_CHECK(index >= 0 && index < static_cast<int>(model.accessors.size()), path << ": accessor " << index << " missing");
    acc_ = &model.accessors[index];
    MESHLM_CHECK(acc_->bufferView >= 0 && acc_->bufferView < static_cast<int>(model.bufferViews.size()),
                 path << ": accessor " << index << " has no buffer view (sparse accessors are not supported)");
    const auto& view = model.bufferViews[acc_->bufferView];
    MESHLM_CHECK(view.buffer >= 0 && view.buffer < static_cast<int>(model.buffers.size()), path << ": bad buffer index");
    const auto& buffer = model.buffers[view.buffer].data;
    components_ = tinygltf::GetNumComponentsInType(acc_->type);
    component_size_ = tinygltf::GetComponentSizeInBytes(acc_->componentType);
    MESHLM_CHECK(components_ > 0 && component_size_ > 0, path << ": accessor " << index << " has an unknown type");
    stride_ = acc_->ByteStride(view);
    MESHLM_CHECK(stride_ > 0, path << ": accessor " << index << " has a bad stride");
    base_ = view.byteOffset + acc_->byteOffset;
    const std::size_t needed = acc_->count == 0 ? 0 : base_ + (acc_->count - 1) * stride_ + components_ * component_size_;
    MESHLM_CHECK(needed <= buffer.size(), path << ": accessor " << index << " reads past the end of its buffer");
    data_ = buffer.data();
  }
  std::size_t count() const { return acc_->count; }
  int components() const { return components_; }
  double get(std::size_t i, int c) const {
    const unsigned char* p = data_ + base_ + i * stride_ + c * component_size_;
    switch (acc_->componentType) {
      case TINYGLTF_COMPONENT_TYPE_FLOAT: { float v; std::memcpy(&v, p, 4); return v; }
      case TINYGLTF_COMPONENT_TYPE_DOUBLE: { double v; std::memcpy(&v, p, 8); return v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: { std::uint32_t v; std::memcpy(&v, p, 4); return v; }
      case TINYGLTF_COMPONENT_TYPE_INT: { std::int32_t v; std::memcpy(&v, p, 4); return v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: { std::uint16_t v; std::memcpy(&v, p, 2); return v; }
      case TINYGLTF_COMPONENT_TYPE_SHORT: { std::int16_t v; std::memcpy(&v, p, 2); return v; }
      case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return *p;
      case TINYGLTF_COMPONENT_TYPE_BYTE: return static_cast<std::int8_t>(*p);
    }
    return 0;
  }

 private:
  const tinygltf::Accessor* acc_;
  const unsigned char* data_ = nullptr;
  std::size_t base_ = 0, stride_ = 0;
  int components_ = 0, component_size_ = 0;
};

}  // namespace

Mesh read_gltf(const std::string& path) {
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(skip_image, nullptr);
  tinygltf::Model model;
  std::string err, warn;
  const bool binary = path.size() >= 4 && (path.substr(path.size() - 4) == ".glb" || path.substr(path.size() - 4) == ".GLB");
  const bool ok = binary ? loader.LoadBinaryFromFile(&model, &err, &warn, path) : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  MESHLM_CHECK(ok, path << ": not a readable glTF file: " << (err.empty() ? "unknown error" : err));

  std::vector<double> xyz;
  std::vector<int> tri;
  std::function<void(int, const Eigen::Matrix4d&, int)> visit = [&](int index, const Eigen::Matrix4d& parent, int depth) {
    MESHLM_CHECK(index >= 0 && index < static_cast<int>(model.nodes.size()) && depth < 64, path << ": bad node " << index);
    const tinygltf::Node& node = model.nodes[index];
    const Eigen::Matrix4d world = parent * node_matrix(node);
    if (node.mesh >= 0) {
      MESHLM_CHECK(node.mesh < static_cast<int>(model.meshes.size()), path << ": node " << index << " has a bad mesh");
      for (const auto& prim : model.meshes[node.mesh].primitives) {
        const int mode = prim.mode < 0 ? TINYGLTF_MODE_TRIANGLES : prim.mode;
        if (mode != TINYGLTF_MODE_TRIANGLES && mode != TINYGLTF_MODE_TRIANGLE_STRIP && mode != TINYGLTF_MODE_TRIANGLE_FAN) continue;
        auto pos = prim.attributes.find("POSITION");
        if (pos == prim.attributes.end()) continue;
        const AccessorView positions(model, pos->second, path);
        MESHLM_CHECK(positions.components() == 3, path << ": POSITION is not a 3-vector");
        const int base = static_cast<int>(xyz.size() / 3);
        for (std::size_t i = 0; i < positions.count(); ++i) {
          const Eigen::Vector4d p = world * Eigen::Vector4d(positions.get(i, 0), positions.get(i, 1), positions.get(i, 2), 1.0);
          xyz.insert(xyz.end(), {p(0), p(1), p(2)});
        }
        std::vector<long> idx;
        if (prim.indices >= 0) {
          const AccessorView indices(model, prim.indices, path);
          for (std::size_t i = 0; i < indices.count(); ++i) idx.push_back(static_cast<long>(indices.get(i, 0)));
        } else {
          for (std::size_t i = 0; i < positions.count(); ++i) idx.push_back(static_cast<long>(i));
        }
        for (long i : idx)
          MESHLM_CHECK(i >= 0 && i < static_cast<long>(positions.count()), path << ": index " << i << " out of range");
        auto add = [&](long a, long b, long c) { tri.insert(tri.end(), {base + static_cast<int>(a), base + static_cast<int>(b), base + static_cast<int>(c)}); };
        if (mode == TINYGLTF_MODE_TRIANGLES) {
          for (std::size_t i = 0; i + 2 < idx.size(); i += 3) add(idx[i], idx[i + 1], idx[i + 2]);
        } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
          for (std::size_t i = 0; i + 2 < idx.size(); ++i) i % 2 ? add(idx[i + 1], idx[i], idx[i + 2]) : add(idx[i], idx[i + 1], idx[i + 2]);
        } else {
          for (std::size_t i = 1; i + 1 < idx.size(); ++i) add(idx[0], idx[i], idx[i + 1]);
        }
      }
    }
    for (int child : node.children) visit(child, world, depth + 1);
  };
  std::vector<int> roots;
  if (!model.scenes.empty()) {
    const int scene = model.defaultScene >= 0 && model.defaultScene < static_cast<int>(model.scenes.size()) ? model.defaultScene : 0;
    roots = model.scenes[scene].nodes;
  } else {
    for (int i = 0; i < static_cast<int>(model.nodes.size()); ++i) roots.push_back(i);
  }
  for (int r : roots) visit(r, Eigen::Matrix4d::Identity(), 0);
  Mesh m;
  m.vertices = Eigen::Map<const Vertices>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
  m.faces = Eigen::Map<const Faces>(tri.data(), static_cast<Eigen::Index>(tri.size() / 3), 3);
  return m;
}

}  // namespace meshlm
