#include "eval/report_html.hpp"

#include <filesystem>
#include <sstream>

#include "core/number_format.hpp"
#include "data/io/mesh_io.hpp"
#include "eval/report.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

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

std::string metrics_table(const EvalSummary& s) {
  std::ostringstream out;
  const auto td = [&](const std::string& name, double mean, double scale, int precision) {
    return "<td>" + summary_cell(s, name, mean, scale, precision) + "</td>";
  };
  out << "<table><tr><th></th><th>CD (x10<sup>-2</sup>)</th><th>ECD (x10<sup>-2</sup>)</th><th>NC</th><th>#V</th><th>#F</th>"
         "<th>V_Ratio</th><th>F_Ratio</th><th>S_Ratio</th><th>Perplexity</th><th>Condition accuracy</th></tr>";
  out << "<tr><td>generated</td>" << td("cd", s.cd, 100, 3) << td("ecd", s.ecd, 100, 3) << td("nc", s.nc, 1, 3)
      << td("num_v", s.num_v, 1, 1) << td("num_f", s.num_f, 1, 1) << td("v_ratio", s.v_ratio, 1, 3)
      << td("f_ratio", s.f_ratio, 1, 3) << td("s_ratio", s.s_ratio, 1, 3) << "<td>" << format_fixed(s.perplexity)
      << "</td>" << td("condition_accuracy", s.condition_accuracy, 1, 3) << "</tr>";
  out << "<tr><td>sampling floor</td>" << td("floor_cd", s.floor_cd, 100, 3) << td("floor_ecd", s.floor_ecd, 100, 3)
      << td("floor_nc", s.floor_nc, 1, 3) << "<td colspan=8>ground truth against an independent resampling of itself</td></tr></table>";
  return out.str();
}

}  // namespace

std::string report_html(const EvalSummary& s, const EvalOptions& o) {
  std::ostringstream out, meshes;
  out << "<!doctype html><html><head><meta charset='utf-8'><title>meshlm eval</title><style>"
         "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}td,th{border:1px solid #ccc;padding:4px 8px}"
         "canvas{border:1px solid #ddd;cursor:grab}.pair{display:inline-block;margin:1em;vertical-align:top}"
         ".miss{color:#a00}</style></head><body>";
  out << "<h1>meshlm evaluation</h1><p>checkpoint <code>" << html_escape(s.checkpoint) << "</code>, data <code>"
      << html_escape(s.data) << "</code>, tokenizer <b>" << s.tokenizer << "</b>, " << o.samples
      << " metric samples per mesh, faces scale " << o.faces_scale << ".</p>";
  out << metrics_table(s);
  out << "<p>Brackets: 95% bootstrap intervals over the samples. Condition accuracy: the share of samples whose generation "
         "is nearer its own ground truth than any other of the " << s.samples << " evaluated (Chamfer on "
      << o.condition_samples << " samples per mesh).</p>";
  out << "<p>" << s.samples << " samples: " << s.decoded << " decoded, " << s.decode_failures << " failed to decode, "
      << s.length_limited << " hit the token limit without eos, " << s.not_encodable << " ground truths not encodable, "
      << s.ecd_undefined << " with ECD undefined (edges on one side only). Per-sample numbers: <a href='samples.csv'>samples.csv</a>.</p>";
  bool any_failure = false;
  for (const auto& r : s.rows) {
    if (r.decoded && r.gt_note.empty()) continue;
    if (!any_failure) out << "<h2>Failures and notes</h2><ul>";
    any_failure = true;
    out << "<li><b>" << html_escape(r.uid) << "</b>: " << r.status;
    if (!r.decode_error.empty()) out << ", " << html_escape(r.decode_error);
    if (!r.gt_note.empty()) out << "; ground truth: " << html_escape(r.gt_note);
    out << "</li>";
  }
  if (any_failure) out << "</ul>";
  out << "<h2>Ground truth | generation</h2><p>Both of a pair from the same view; drag either to turn both.</p>";
  meshes << "const MESHES = {";
  const fs::path dir = fs::path(o.out) / "meshes";
  for (std::size_t i = 0; i < s.rows.size() && static_cast<int>(i) < o.report_samples; ++i) {
    const auto& r = s.rows[i];
    const std::string stem = sample_file_stem(r.uid, i);
    meshes << "'gt" << i << "':" << mesh_json((dir / (stem + ".gt.obj")).string()) << ",'gen" << i
           << "':" << mesh_json((dir / (stem + ".gen.obj")).string()) << ",";
    out << "<div class='pair'><div>" << html_escape(r.uid) << " (" << r.gt_faces << " faces; generated "
        << (r.decoded ? std::to_string(r.num_f) + " faces, CD " + format_fixed(r.metrics.cd * 100) + "e-2, floor " +
                             format_fixed(r.floor.cd * 100) + "e-2"
                       : "no mesh: " + r.status)
        << ")</div>";
    if (r.decoded && !r.condition_correct)
      out << "<div class='miss'>nearest ground truth: " << html_escape(r.nearest_uid) << "</div>";
    out << "<canvas width=260 height=260 data-mesh='gt" << i << "'></canvas><canvas width=260 height=260 data-mesh='gen" << i
        << "'></canvas></div>";
  }
  meshes << "};";
  out << "<script>" << meshes.str() << kViewerScript << "</script></body></html>\n";
  return out.str();
}

}  // namespace meshlm
