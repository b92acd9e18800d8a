#include "data/io/assimp_reader.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <functional>

#include "core/error.hpp"

namespace meshlm {

const std::vector<std::string>& assimp_extensions() {
  // Mesh formats only: Assimp also claims .xml, .raw, .pk3 (a zip), motion
  // and camera files, which a folder scan must not pick up as meshes.
  static const std::vector<std::string> ext = {".fbx", ".dae", ".zae", ".3ds", ".ac", ".ac3d", ".acc", ".b3d", ".md2",
                                               ".md3", ".md5mesh", ".mdc", ".ase", ".x", ".lwo", ".lxo", ".blend",
                                               ".ms3d", ".x3d", ".3mf", ".irrmesh", ".cob", ".dxf", ".nff", ".smd",
                                               ".q3o", ".q3s", ".xgl", ".zgl", ".ogex", ".amf", ".3d", ".iqm", ".hmp"};
  return ext;
}

Mesh read_with_assimp(const std::string& path) {
  Assimp::Importer importer;
  // Points and lines are dropped by the importer itself once sorted out.
  importer.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
  const aiScene* scene = importer.ReadFile(path, aiProcess_ValidateDataStructure | aiProcess_Triangulate | aiProcess_SortByPType);
  MESHLM_CHECK(scene && !(scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE) && scene->mRootNode,
               path << ": not a readable mesh: " << importer.GetErrorString());
  std::vector<double> xyz;
  std::vector<int> tri;
  // Each node's meshes in world coordinates: the product of the transforms
  // from the root down.
  std::function<void(const aiNode*, const aiMatrix4x4&)> visit = [&](const aiNode* node, const aiMatrix4x4& parent) {
    const aiMatrix4x4 world = parent * node->mTransformation;
    for (unsigned m = 0; m < node->mNumMeshes; ++m) {
      const aiMesh* mesh = scene->mMeshes[node->mMeshes[m]];
      const int base = static_cast<int>(xyz.size() / 3);
      for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
        const aiVector3D p = world * mesh->mVertices[v];
        xyz.insert(xyz.end(), {p.x, p.y, p.z});
      }
      for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
        const aiFace& face = mesh->mFaces[f];
        if (face.mNumIndices != 3) continue;  // a point or line the importer kept
        for (unsigned k = 0; k < 3; ++k) {
          MESHLM_CHECK(face.mIndices[k] < mesh->mNumVertices,
                       path << ": mesh '" << mesh->mName.C_Str() << "' face " << f << " refers to a vertex it does not have");
          tri.push_back(base + static_cast<int>(face.mIndices[k]));
        }
      }
    }
    for (unsigned c = 0; c < node->mNumChildren; ++c) visit(node->mChildren[c], world);
  };
  visit(scene->mRootNode, aiMatrix4x4());
  MESHLM_CHECK(!tri.empty(), path << ": no triangles (only points, lines or empty meshes)");
  Mesh out;
  out.vertices = Eigen::Map<const Vertices>(xyz.data(), static_cast<Eigen::Index>(xyz.size() / 3), 3);
  out.faces = Eigen::Map<const Faces>(tri.data(), static_cast<Eigen::Index>(tri.size() / 3), 3);
  return out;
}

}  // namespace meshlm
