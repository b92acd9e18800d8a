// Reading meshes from disk in every format of mesh_formats(); writing OBJ and PLY.
#pragma once

#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Loads a triangle mesh; polygons are fan-triangulated (v0, vk, vk+1). Then,
// as the reference pipeline does through trimesh: vertices whose coordinates
// agree to 8 decimals are merged (the first one's coordinates kept) and
// unreferenced vertices dropped. Throws Error naming the file on any failure
// (missing, unreadable, non-finite coordinates, no faces).
Mesh load_mesh(const std::string& path);

struct MeshFormat {
  std::string extension;  // lower case, with the dot
  std::string reader;     // which library reads it
  Mesh (*read)(const std::string& path);  // the raw mesh, before load_mesh's checks and merge
};

// Every extension load_mesh reads: the one list that folder scans, error
// messages, `meshlm formats` and scripts/corpus.sh go by.
const std::vector<MeshFormat>& mesh_formats();

// True for file extensions load_mesh understands (case-insensitive).
bool is_mesh_file(const std::string& path);

// Writes vertices and 1-based faces as Wavefront OBJ, through a temporary
// file renamed into place, so that a failed write leaves no partial file.
void write_obj(const std::string& path, const Mesh& mesh);

// Writes ASCII PLY the same way (vertex x y z as float, faces as int lists).
void write_ply(const std::string& path, const Mesh& mesh);

// write_obj or write_ply by the file's extension; Error for any other.
void write_mesh(const std::string& path, const Mesh& mesh);

}  // namespace meshlm
