#include "eval/mesh_viewer.hpp"

#include <filesystem>
#include <sstream>

#include "core/number_format.hpp"
#include "data/io/mesh_io.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

// Flat shading in painter's order. A pair's two canvases share one view: the
// same centre and scale (chosen so that both meshes fit whole under any
// rotation, from the radius of the sphere around the centre that holds all of
// their vertices) and the same rotation (dragging either turns both).
const char* kViewerScript = R"JS(
function frame(meshes) {
  let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const m of meshes) if (m) for (let i = 0; i < m.v.length; i += 3)
    for (let k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], m.v[i + k]); hi[k] = Math.max(hi[k], m.v[i + k]); }
  if (!isFinite(lo[0])) return {c: [0, 0, 0], r: 1};
  const c = [0, 1, 2].map(k => (lo[k] + hi[k]) / 2);
  let r = 1e-6;
  for (const m of meshes) if (m) for (let i = 0; i < m.v.length; i += 3)
    r = Math.max(r, Math.hypot(m.v[i] - c[0], m.v[i + 1] - c[1], m.v[i + 2] - c[2]));
  return {c, r};
}
function draw(canvas, mesh, view) {
  const g = canvas.getContext('2d'), w = canvas.width, h = canvas.height;
  g.fillStyle = '#fff'; g.fillRect(0, 0, w, h);
  if (!mesh) { g.fillStyle = '#a00'; g.fillText('no mesh', 10, 20); return; }
  const cy = Math.cos(view.yaw), sy = Math.sin(view.yaw), cp = Math.cos(view.pitch), sp = Math.sin(view.pitch);
  const p = [];
  for (let i = 0; i < mesh.v.length; i += 3) {
    const x = mesh.v[i] - view.c[0], y = mesh.v[i + 1] - view.c[1], z = mesh.v[i + 2] - view.c[2];
    const x1 = cy * x + sy * z, z1 = -sy * x + cy * z;
    p.push([x1, cp * y - sp * z1, sp * y + cp * z1]);
  }
  const tris = [];
  for (let i = 0; i < mesh.f.length; i += 3) {
    const a = p[mesh.f[i]], b = p[mesh.f[i + 1]], c = p[mesh.f[i + 2]];
    const ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2], vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    const len = Math.hypot(nx, ny, nz) || 1;
    tris.push([a, b, c, Math.abs(nz / len) * 0.75 + Math.abs(ny / len) * 0.15 + 0.1, (a[2] + b[2] + c[2]) / 3]);
  }
  tris.sort((s, t) => s[4] - t[4]);
  const s = 0.47 * Math.min(w, h) / view.r;
  for (const t of tris) {
    const shade = Math.round(255 * Math.min(1, t[3]));
    g.fillStyle = g.strokeStyle = 'rgb(' + shade + ',' + shade + ',' + Math.min(255, shade + 30) + ')';
    g.beginPath();
    for (let k = 0; k < 3; ++k) g[k ? 'lineTo' : 'moveTo'](w / 2 + s * t[k][0], h / 2 - s * t[k][1]);
    g.closePath(); g.fill(); g.stroke();
  }
}
document.querySelectorAll('.pair').forEach(pair => {
  const canvases = [...pair.querySelectorAll('canvas[data-mesh]')];
  const meshes = canvases.map(c => MESHES[c.dataset.mesh]);
  const view = Object.assign({yaw: 0.6, pitch: 0.4}, frame(meshes));
  const redraw = () => canvases.forEach((c, k) => draw(c, meshes[k], view));
  let drag = null;
  canvases.forEach(c => {
    c.onmousedown = e => drag = [e.clientX, e.clientY, view.yaw, view.pitch];
    c.onmousemove = e => { if (!drag) return; view.yaw = drag[2] + (e.clientX - drag[0]) / 100; view.pitch = drag[3] + (e.clientY - drag[1]) / 100; redraw(); };
  });
  window.addEventListener('mouseup', () => drag = null);
  redraw();
});
)JS";

}  // namespace

const char* mesh_viewer_script() { return kViewerScript; }

std::string mesh_json(const std::string& path) {
  if (!fs::exists(path)) return "null";
  const Mesh m = load_mesh(path);
  std::ostringstream out;
  out << "{\"v\":[";
  for (Eigen::Index i = 0; i < m.vertices.rows(); ++i)
    out << (i ? "," : "") << format_fixed(m.vertices(i, 0), 4) << "," << format_fixed(m.vertices(i, 1), 4) << ","
        << format_fixed(m.vertices(i, 2), 4);
  out << "],\"f\":[";
  for (Eigen::Index i = 0; i < m.faces.rows(); ++i)
    out << (i ? "," : "") << m.faces(i, 0) << "," << m.faces(i, 1) << "," << m.faces(i, 2);
  out << "]}";
  return out.str();
}

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else out += c;
  }
  return out;
}

}  // namespace meshlm
