#include "eval/report_html.hpp"

#include <cmath>
#include <filesystem>
#include <sstream>

#include "core/number_format.hpp"
#include "core/reference_pick.hpp"
#include "data/io/mesh_io.hpp"
#include "eval/mesh_viewer.hpp"
#include "eval/report.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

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
      << td("floor_nc", s.floor_nc, 1, 3) << "<td colspan=8>ground truth against an independent resampling of itself</td></tr>";
  if (s.has_retrieval)
    out << "<tr><td>retrieval</td>" << td("retrieval_cd", s.retrieval_cd, 100, 3) << td("retrieval_ecd", s.retrieval_ecd, 100, 3)
        << td("retrieval_nc", s.retrieval_nc, 1, 3) << "<td></td>" << td("retrieval_num_f", s.retrieval_num_f, 1, 1) << "<td></td>"
        << td("retrieval_f_ratio", s.retrieval_f_ratio, 1, 3)
        << "<td colspan=3>the training mesh whose cloud is nearest the evaluated cloud"
        << (s.retrieval_fit != "none" ? ", " + retrieval_fit_phrase(s.retrieval_fit) : "") << ": the lookup table to beat</td></tr>";
  if (s.candidates > 1)
    out << "<tr><td>oracle of " << s.candidates << " candidates</td>" << td("oracle_cd", s.oracle_cd, 100, 3)
        << "<td colspan=9>the candidate nearest the ground truth: an upper bound, which needs the truth</td></tr>";
  if (s.has_retrieval)
    out << "<tr><td>hybrid</td>" << td("hybrid_cd", s.hybrid_cd, 100, 3)
        << "<td colspan=9>per shape the generation or the retrieved mesh, whichever lies nearer the input cloud</td></tr>";
  out << "</table>";
  return out.str();
}

// CD's two directions and the connectivity shares.
std::string split_table_html(const EvalSummary& s) {
  std::ostringstream out;
  const auto td = [&](const std::string& name, double mean, double scale) {
    return "<td>" + summary_cell(s, name, mean, scale, 3) + "</td>";
  };
  out << "<table><tr><th></th><th>CD generation &rarr; truth: strays (x10<sup>-2</sup>)</th><th>CD truth &rarr; generation: "
         "missing (x10<sup>-2</sup>)</th><th>boundary edges</th><th>near misses</th><th>median V/F</th></tr>";
  out << "<tr><td>generated</td>" << td("cd_precision", s.cd_precision, 100) << td("cd_completeness", s.cd_completeness, 100)
      << td("boundary_edges", s.boundary_edges, 1) << td("near_misses", s.near_misses, 1) << "<td>"
      << format_fixed(s.median_v_per_f, 2) << "</td></tr>";
  if (s.has_retrieval)
    out << "<tr><td>retrieval</td>" << td("retrieval_cd_precision", s.retrieval_cd_precision, 100)
        << td("retrieval_cd_completeness", s.retrieval_cd_completeness, 100)
        << td("retrieval_boundary_edges", s.retrieval_boundary_edges, 1) << td("retrieval_near_misses", s.retrieval_near_misses, 1)
        << "<td></td></tr>";
  out << "<tr><td>ground truth</td><td></td><td></td>" << td("gt_boundary_edges", s.gt_boundary_edges, 1)
      << td("gt_near_misses", s.gt_near_misses, 1) << "<td>" << format_fixed(s.gt_median_v_per_f, 2) << "</td></tr></table>";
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
  if (s.has_retrieval)
    out << "<p><b>" << html_escape(paired_line(s.paired_retrieval)) << "</b></p>";
  out << split_table_html(s);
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
  if (s.has_retrieval)
    out << "<p>Generations against their nearest training mesh: CD " << summary_cell(s, "nearest_train_cd", s.nearest_train_cd, 100, 3)
        << " x10<sup>-2</sup>; an exact copy of those meshes would score "
        << summary_cell(s, "nearest_train_floor", s.nearest_train_floor, 100, 3)
        << " at the same sampling (fewer points than the metrics, so above their floor): near that, the model copied a "
           "training mesh.</p>";
  if (s.has_reference)
    out << "<p>References (" << html_escape(s.reference_pick) << "): generations lie "
        << summary_cell(s, "reference_cd", s.reference_cd, 100, 3) << " x10<sup>-2</sup> from the mesh they edited; a copy of it "
        << summary_cell(s, "reference_floor", s.reference_floor, 100, 3) << "; per shape "
        << summary_cell(s, "reference_ratio", s.reference_ratio, 1, 2) << " times the copy floor (1: a copy).</p>";
  out << "<h2>Ground truth | " << (s.has_reference ? "reference | " : "") << "generation" << (s.has_retrieval ? " | retrieval" : "")
      << "</h2><p>All of a row from the same view; drag any to turn them all.</p>";
  meshes << "const MESHES = {";
  const fs::path dir = fs::path(o.out) / "meshes";
  for (std::size_t i = 0; i < s.rows.size() && static_cast<int>(i) < o.report_samples; ++i) {
    const auto& r = s.rows[i];
    const std::string stem = sample_file_stem(r.uid, i);
    meshes << "'gt" << i << "':" << mesh_json((dir / (stem + ".gt.obj")).string()) << ",'gen" << i
           << "':" << mesh_json((dir / (stem + ".gen.obj")).string()) << ",'ret" << i
           << "':" << mesh_json((dir / (stem + ".ret.obj")).string()) << ",'ref" << i
           << "':" << mesh_json((dir / (stem + ".ref.obj")).string()) << ",";
    out << "<div class='pair'><div>" << html_escape(r.uid) << " (" << r.gt_faces << " faces; generated "
        << (r.decoded ? std::to_string(r.num_f) + " faces, CD " + format_fixed(r.metrics.cd * 100) + "e-2, floor " +
                             format_fixed(r.floor.cd * 100) + "e-2"
                       : "no mesh: " + r.status)
        << ")</div>";
    if (r.decoded && !r.condition_correct)
      out << "<div class='miss'>nearest ground truth: " << html_escape(r.nearest_uid) << "</div>";
    if (r.has_retrieval)
      out << "<div>retrieved " << html_escape(r.retrieved_uid) << ": CD " << format_fixed(r.retrieval.cd * 100) << "e-2"
          << (r.decoded ? "; generation's nearest training mesh " + html_escape(r.nearest_train_uid) + " at " +
                              format_fixed(r.nearest_train_cd * 100) + "e-2 (a copy: " +
                              format_fixed(r.nearest_train_floor * 100) + "e-2)"
                        : "")
          << "</div>";
    if (!r.reference_uid.empty())
      out << "<div>reference " << html_escape(r.reference_uid)
          << (std::isfinite(r.reference_cd) ? ": the generation lies " + format_fixed(r.reference_cd * 100) + "e-2 from it (a copy: " +
                                                  format_fixed(r.reference_floor * 100) + "e-2)"
                                            : "")
          << "</div>";
    out << "<canvas width=260 height=260 data-mesh='gt" << i << "'></canvas>";
    if (!r.reference_uid.empty()) out << "<canvas width=260 height=260 data-mesh='ref" << i << "'></canvas>";
    out << "<canvas width=260 height=260 data-mesh='gen" << i << "'></canvas>";
    if (r.has_retrieval) out << "<canvas width=260 height=260 data-mesh='ret" << i << "'></canvas>";
    out << "</div>";
  }
  meshes << "};";
  out << "<script>" << meshes.str() << mesh_viewer_script() << "</script></body></html>\n";
  return out.str();
}

}  // namespace meshlm
