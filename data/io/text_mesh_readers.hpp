// Double-precision readers for the text formats OBJ and OFF.
//
// OpenMesh parses OBJ and OFF coordinates as single-precision floats, which
// moves vertices that sit on a quantization boundary into the neighbouring
// bin (6 of the 400 dev-corpus meshes tokenized differently from the
// reference because of it). These readers keep every digit and report errors
// with the file's line number.
#pragma once

#include <string>

#include "data/mesh/mesh.hpp"

namespace meshlm {

// Polygons are fan-triangulated (v0, vk, vk+1); OBJ's negative (relative)
// indices and v/vt/vn forms are accepted; other statements are ignored.
Mesh read_obj(const std::string& path);
Mesh read_off(const std::string& path);

}  // namespace meshlm
