// The offline 3-D viewer of the HTML reports: meshes as inline JSON, drawn on
// plain canvases; the canvases of one `.pair` element share one camera.
#pragma once

#include <string>

namespace meshlm {

// `{"v":[...],"f":[...]}` of a mesh file, or "null" when it does not exist.
std::string mesh_json(const std::string& path);

// The script that draws every `canvas[data-mesh]` from a global MESHES map.
const char* mesh_viewer_script();

std::string html_escape(const std::string& s);

}  // namespace meshlm
