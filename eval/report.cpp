#include "eval/report.hpp"

#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/number_format.hpp"
#include "core/reference_pick.hpp"
#include "eval/report_html.hpp"
#include "eval/snap_fit.hpp"

namespace meshlm {

namespace fs = std::filesystem;

namespace {

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c == '\n' ? ' ' : c);
  return out + "\"";
}

std::string finite_or_empty(double v) { return std::isfinite(v) ? format_fixed(v, 6) : ""; }

// Every candidate's score, ';' between them ("" for no mesh).
std::string joined_scores(const std::vector<double>& scores) {
  std::string out;
  for (std::size_t i = 0; i < scores.size(); ++i) out += (i ? ";" : "") + finite_or_empty(scores[i]);
  return out;
}

nlohmann::json scores_json(const std::vector<double>& scores) {
  nlohmann::json a = nlohmann::json::array();
  for (double v : scores) a.push_back(json_number(v));
  return a;
}

// Stretch factors x y z, space-separated ("": not fitted).
std::string factors_field(const Eigen::Vector3d& f) {
  if (!f.allFinite()) return "";
  return format_fixed(f(0), 4) + " " + format_fixed(f(1), 4) + " " + format_fixed(f(2), 4);
}

std::string samples_csv(const EvalSummary& s) {
  std::ostringstream out;
  out << "uid,gt_vertices,gt_faces,gt_tokens,s_ratio,num_v,num_f,v_ratio,f_ratio,cd,ecd,nc,floor_cd,floor_ecd,floor_nc,"
         "generated_tokens,status,decoded,decode_error,gt_note,seconds,nearest_uid,own_distance,nearest_distance,"
         "condition_correct,first_difference,retrieved_uid,retrieved_faces,retrieval_cd,retrieval_ecd,retrieval_nc,"
         "nearest_train_uid,nearest_train_cd,nearest_train_floor,cd_precision,cd_completeness,boundary_edges,near_misses,"
         "gt_boundary_edges,gt_near_misses,retrieval_cd_precision,retrieval_cd_completeness,retrieval_boundary_edges,"
         "retrieval_near_misses,chosen_candidate,candidate_scores,oracle_candidate,oracle_cd,retrieval_score,hybrid_retrieved,"
         "hybrid_cd,reference_uid,reference_cd,reference_floor,retrieval_factors,reference_factors\n";
  for (const auto& r : s.rows) {
    out << csv_field(r.uid) << "," << r.gt_vertices << "," << r.gt_faces << "," << r.gt_tokens << "," << format_fixed(r.s_ratio, 4) << ","
        << r.num_v << "," << r.num_f << ","
        << (r.decoded ? format_fixed(static_cast<double>(r.num_v) / r.gt_vertices, 4) : "") << ","
        << (r.decoded ? format_fixed(static_cast<double>(r.num_f) / r.gt_faces, 4) : "") << ","
        << (r.decoded ? format_fixed(r.metrics.cd, 6) : "") << "," << (r.decoded ? format_fixed(r.metrics.ecd, 6) : "") << ","
        << (r.decoded ? format_fixed(r.metrics.nc, 6) : "") << "," << format_fixed(r.floor.cd, 6) << "," << format_fixed(r.floor.ecd, 6) << ","
        << format_fixed(r.floor.nc, 6) << "," << r.generated_tokens << "," << r.status << "," << (r.decoded ? 1 : 0) << ","
        << csv_field(r.decode_error) << "," << csv_field(r.gt_note) << "," << format_fixed(r.seconds, 3) << ","
        << csv_field(r.nearest_uid) << "," << (r.decoded ? format_fixed(r.own_distance, 6) : "") << ","
        << (r.decoded ? format_fixed(r.nearest_distance, 6) : "") << "," << (r.condition_correct ? 1 : 0) << ","
        << (r.first_difference >= -1 ? std::to_string(r.first_difference) : "") << "," << csv_field(r.retrieved_uid) << ","
        << (r.has_retrieval ? std::to_string(r.retrieved_faces) : "") << ","
        << (r.has_retrieval ? format_fixed(r.retrieval.cd, 6) : "") << "," << (r.has_retrieval ? format_fixed(r.retrieval.ecd, 6) : "")
        << "," << (r.has_retrieval ? format_fixed(r.retrieval.nc, 6) : "") << "," << csv_field(r.nearest_train_uid) << ","
        << (std::isfinite(r.nearest_train_cd) ? format_fixed(r.nearest_train_cd, 6) : "") << ","
        << (std::isfinite(r.nearest_train_floor) ? format_fixed(r.nearest_train_floor, 6) : "") << ","
        << (r.decoded ? format_fixed(r.metrics.cd_precision, 6) : "") << ","
        << (r.decoded ? format_fixed(r.metrics.cd_completeness, 6) : "") << "," << finite_or_empty(r.boundary_edges) << ","
        << finite_or_empty(r.near_misses) << "," << finite_or_empty(r.gt_boundary_edges) << "," << finite_or_empty(r.gt_near_misses)
        << "," << (r.has_retrieval ? format_fixed(r.retrieval.cd_precision, 6) : "") << ","
        << (r.has_retrieval ? format_fixed(r.retrieval.cd_completeness, 6) : "") << ","
        << finite_or_empty(r.retrieval_boundary_edges) << "," << finite_or_empty(r.retrieval_near_misses) << ","
        << r.chosen_candidate << "," << joined_scores(r.candidate_scores) << ","
        << (r.oracle_candidate >= 0 ? std::to_string(r.oracle_candidate) : "") << "," << finite_or_empty(r.oracle_cd) << ","
        << finite_or_empty(r.retrieval_score) << "," << (r.has_retrieval ? (r.hybrid_retrieved ? "1" : "0") : "") << ","
        << finite_or_empty(r.hybrid_cd) << "," << csv_field(r.reference_uid) << "," << finite_or_empty(r.reference_cd) << ","
        << finite_or_empty(r.reference_floor) << "," << factors_field(r.retrieval_factors) << ","
        << factors_field(r.reference_factors) << "\n";
  }
  return out.str();
}

nlohmann::json paired_json(const PairedDifference& p) {
  return {{"cd_difference", json_number(p.difference.mean)},
          {"ci95", {json_number(p.difference.lo), json_number(p.difference.hi)}},
          {"n", p.difference.n},
          {"wins", p.wins},
          {"shapes", p.shapes},
          {"method", "per-shape CD, generation minus retrieval, over shapes with a generation; paired percentile "
                     "bootstrap over those shapes; wins: shapes whose generation's CD is below retrieval's, out of all "
                     "shapes (no generation is no win)"}};
}

nlohmann::json summary_json(const EvalSummary& s, const EvalOptions& o) {
  nlohmann::json j;
  j["cd"] = json_number(s.cd);
  j["cd_precision"] = json_number(s.cd_precision);
  j["cd_completeness"] = json_number(s.cd_completeness);
  j["ecd"] = json_number(s.ecd);
  j["nc"] = json_number(s.nc);
  j["num_v"] = json_number(s.num_v);
  j["num_f"] = json_number(s.num_f);
  j["v_ratio"] = json_number(s.v_ratio);
  j["f_ratio"] = json_number(s.f_ratio);
  j["s_ratio"] = json_number(s.s_ratio);
  j["perplexity"] = json_number(s.perplexity);
  j["condition_accuracy"] = json_number(s.condition_accuracy);
  j["connectivity"] = {{"boundary_edges", json_number(s.boundary_edges)},
                       {"near_misses", json_number(s.near_misses)},
                       {"median_v_per_f", json_number(s.median_v_per_f)},
                       {"gt_boundary_edges", json_number(s.gt_boundary_edges)},
                       {"gt_near_misses", json_number(s.gt_near_misses)},
                       {"gt_median_v_per_f", json_number(s.gt_median_v_per_f)},
                       {"method", "boundary_edges: edges of one face over distinct edges; near_misses: vertices with another "
                                  "within one quantization bin (1/bins) over vertices; means over decoded generations and "
                                  "over ground truths; median_v_per_f: median vertices per face"}};
  nlohmann::json ci = nlohmann::json::object();
  for (const auto& [name, interval] : s.intervals) ci[name] = {json_number(interval.lo), json_number(interval.hi)};
  j["ci95"] = ci;
  j["bootstrap"] = {{"method", "percentile bootstrap over samples"},
                    {"resamples", o.bootstrap.resamples},
                    {"level", o.bootstrap.level},
                    {"seed", o.bootstrap.seed}};
  j["condition"] = {{"samples", o.condition_samples},
                    {"distance", "Chamfer (both ways, unsquared) to every evaluated ground truth"},
                    {"seconds", s.condition_seconds}};
  j["seconds"] = {{"generation", s.generation_seconds}, {"metrics", s.metric_seconds}, {"condition", s.condition_seconds}};
  j["generation"] = {{"batch", o.batch},
                     {"tokens", s.generated_tokens},
                     {"tokens_per_s", json_number(s.generation_seconds > 0 ? s.generated_tokens / s.generation_seconds : 0.0)}};
  j["exact"] = s.exact;
  j["first_token_wrong"] = s.first_token_wrong;
  j["decode_failures"] = s.decode_failures;
  j["samples"] = s.samples;
  j["decoded"] = s.decoded;
  j["length_limited"] = s.length_limited;
  j["not_encodable"] = s.not_encodable;
  j["ecd_undefined"] = s.ecd_undefined;
  j["perplexity_tokens"] = s.perplexity_tokens;
  j["sampling_floor"] = {{"cd", json_number(s.floor_cd)}, {"ecd", json_number(s.floor_ecd)}, {"nc", json_number(s.floor_nc)}};
  if (s.has_retrieval)
    j["retrieval"] = {{"cd", json_number(s.retrieval_cd)},
                      {"ecd", json_number(s.retrieval_ecd)},
                      {"nc", json_number(s.retrieval_nc)},
                      {"num_f", json_number(s.retrieval_num_f)},
                      {"f_ratio", json_number(s.retrieval_f_ratio)},
                      {"cd_precision", json_number(s.retrieval_cd_precision)},
                      {"cd_completeness", json_number(s.retrieval_cd_completeness)},
                      {"boundary_edges", json_number(s.retrieval_boundary_edges)},
                      {"near_misses", json_number(s.retrieval_near_misses)},
                      {"paired", paired_json(s.paired_retrieval)},
                      {"hybrid",
                       {{"cd", json_number(s.hybrid_cd)},
                        {"retrieved_share", json_number(s.hybrid_retrieved_share)},
                        {"paired", paired_json(s.paired_hybrid)},
                        {"method", "per shape, the chosen generation or the retrieved mesh, whichever lies nearer the input "
                                   "cloud (candidate score); a product of model and lookup, not the model's row"}}},
                      {"nearest_train_cd", json_number(s.nearest_train_cd)},
                      {"nearest_train_floor", json_number(s.nearest_train_floor)},
                      {"train_data", s.retrieval_data},
                      {"fit", s.retrieval_fit},
                      {"method", "the training mesh whose stored cloud is nearest the evaluated cloud (Chamfer on " +
                                     std::to_string(o.retrieval_points) + " points), quantized and cleaned as a generation" +
                                     (s.retrieval_fit != "none"
                                          ? ", then stretched per axis (factors within 1 / " + format_fixed(1 + o.retrieval_fit_scale, 2) +
                                                " .. " + format_fixed(1 + o.retrieval_fit_scale, 2) +
                                                ") to lie nearest the input cloud (never the truth)" +
                                                (s.retrieval_fit == "stretch-snap"
                                                     ? ", then each vertex farther than " + format_fixed(SnapFitOptions{}.max_distance, 3) +
                                                           " from the cloud moved to its nearest cloud point"
                                                     : std::string()) +
                                                "; a model.reference model is shown its reference fitted the same way"
                                          : std::string())}};
  if (s.has_reference)
    j["reference"] = {{"pick", s.reference_pick},
                      {"cd", json_number(s.reference_cd)},
                      {"floor", json_number(s.reference_floor)},
                      {"ratio", json_number(s.reference_ratio)},
                      {"method", "model.reference: each shape's reference is a training mesh of another uid (nearest: the one "
                                 "whose stored cloud is nearest; random: seeded); cd: generation to reference, floor: a copy of "
                                 "the reference to itself, both Chamfer on the retrieval's surface samples; ratio: per-shape "
                                 "cd / floor (1: a copy)"}};
  j["units"] = "cd and ecd are plain distances in the [-0.5, 0.5] frame; tables show them x 10^-2";
  {
    nlohmann::json per_sample = nlohmann::json::array();
    for (const auto& r : s.rows)
      per_sample.push_back({{"uid", r.uid}, {"chosen", r.chosen_candidate}, {"scores", scores_json(r.candidate_scores)},
                            {"oracle", r.oracle_candidate >= 0 ? nlohmann::json(r.oracle_candidate) : nlohmann::json(nullptr)}});
    j["candidates"] = {{"count", s.candidates},
                       {"oracle_cd", json_number(s.oracle_cd)},
                       {"per_sample", per_sample},
                       {"method", "each sample's candidates drawn with seed + i + c * 2^24, scored by two-way Chamfer between "
                                  "the candidate's surface and the input cloud (never the ground truth), the lowest kept; "
                                  "oracle_cd: the candidate nearest the ground truth, an upper bound, not a result"}};
  }
  j["tokenizer"] = s.tokenizer;
  j["checkpoint"] = s.checkpoint;
  j["data"] = s.data;
  j["metric_samples"] = o.samples;
  j["points"] = o.points;
  j["faces_scale"] = o.faces_scale;
  j["seed"] = o.sampling.seed;
  j["kv_cache"] = o.sampling.bfloat16 || o.sampling.kv_bfloat16 ? "bfloat16" : "float32";
  j["products"] = products_path(o.sampling);
  nlohmann::json failures = nlohmann::json::array();
  for (const auto& r : s.rows)
    if (!r.decoded) failures.push_back({{"uid", r.uid}, {"status", r.status}, {"error", r.decode_error}});
  j["failures"] = failures;
  return j;
}

}  // namespace

std::string paired_line(const PairedDifference& p) {
  return "Per shape against retrieval: the generation wins on " + std::to_string(p.wins) + " of " + std::to_string(p.shapes) +
         " shapes; CD difference (generation minus retrieval, negative where the model wins) " +
         format_interval(p.difference.mean, p.difference.lo, p.difference.hi, 100, 3) +
         " x10^-2, paired bootstrap over the " + std::to_string(p.difference.n) + " shapes with a generation.\n";
}

std::string split_table(const EvalSummary& s) {
  std::string md =
      "| | CD generation -> truth, strays (x10^-2) | CD truth -> generation, missing (x10^-2) | boundary edges | near misses | "
      "median V/F |\n|---|---|---|---|---|---|\n";
  md += "| " + s.tokenizer + " | " + summary_cell(s, "cd_precision", s.cd_precision, 100, 3) + " | " +
        summary_cell(s, "cd_completeness", s.cd_completeness, 100, 3) + " | " +
        summary_cell(s, "boundary_edges", s.boundary_edges, 1, 3) + " | " + summary_cell(s, "near_misses", s.near_misses, 1, 3) +
        " | " + format_fixed(s.median_v_per_f, 2) + " |\n";
  if (s.has_retrieval)
    md += "| retrieval | " + summary_cell(s, "retrieval_cd_precision", s.retrieval_cd_precision, 100, 3) + " | " +
          summary_cell(s, "retrieval_cd_completeness", s.retrieval_cd_completeness, 100, 3) + " | " +
          summary_cell(s, "retrieval_boundary_edges", s.retrieval_boundary_edges, 1, 3) + " | " +
          summary_cell(s, "retrieval_near_misses", s.retrieval_near_misses, 1, 3) + " | |\n";
  md += "| ground truth | | | " + summary_cell(s, "gt_boundary_edges", s.gt_boundary_edges, 1, 3) + " | " +
        summary_cell(s, "gt_near_misses", s.gt_near_misses, 1, 3) + " | " + format_fixed(s.gt_median_v_per_f, 2) + " |\n\n";
  return md;
}

std::string sample_file_stem(const std::string& uid, std::size_t index) {
  std::string s = uid;
  for (char& c : s)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.')) c = '_';
  return (s.empty() ? "sample" : s) + "_" + std::to_string(index);
}

std::string table1_header() {
  return "| | CD (x10^-2) | ECD (x10^-2) | NC | #V | #F | V_Ratio | F_Ratio | S_Ratio | Perplexity | Condition accuracy |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|\n";
}

std::string summary_cell(const EvalSummary& s, const std::string& name, double mean, double scale, int precision) {
  const auto it = s.intervals.find(name);
  if (it == s.intervals.end()) return format_fixed(mean * scale, precision);
  return format_interval(mean, it->second.lo, it->second.hi, scale, precision);
}

std::string table1_row(const std::string& name, const EvalSummary& s) {
  return "| " + name + " | " + summary_cell(s, "cd", s.cd, 100, 3) + " | " + summary_cell(s, "ecd", s.ecd, 100, 3) + " | " +
         summary_cell(s, "nc", s.nc, 1, 3) + " | " + summary_cell(s, "num_v", s.num_v, 1, 1) + " | " +
         summary_cell(s, "num_f", s.num_f, 1, 1) + " | " + summary_cell(s, "v_ratio", s.v_ratio, 1, 3) + " | " +
         summary_cell(s, "f_ratio", s.f_ratio, 1, 3) + " | " + summary_cell(s, "s_ratio", s.s_ratio, 1, 3) + " | " +
         format_fixed(s.perplexity) + " | " + summary_cell(s, "condition_accuracy", s.condition_accuracy, 1, 3) + " |\n";
}

void write_eval_report(const EvalSummary& s, const EvalOptions& o) {
  const fs::path out(o.out);
  write_file_atomically(out / "samples.csv", samples_csv(s));
  write_file_atomically(out / "summary.json", summary_json(s, o).dump(2) + "\n");
  std::string md = "# meshlm evaluation\n\n" + table1_header() + table1_row(s.tokenizer, s);
  md += "| sampling floor | " + summary_cell(s, "floor_cd", s.floor_cd, 100, 3) + " | " +
        summary_cell(s, "floor_ecd", s.floor_ecd, 100, 3) + " | " + summary_cell(s, "floor_nc", s.floor_nc, 1, 3) +
        " | | | | | | | |\n";
  if (s.has_retrieval)
    md += std::string("| retrieval (nearest training cloud") + (s.retrieval_fit != "none" ? ", " + retrieval_fit_phrase(s.retrieval_fit) : "") + ") | " + summary_cell(s, "retrieval_cd", s.retrieval_cd, 100, 3) + " | " +
          summary_cell(s, "retrieval_ecd", s.retrieval_ecd, 100, 3) + " | " + summary_cell(s, "retrieval_nc", s.retrieval_nc, 1, 3) +
          " | | " + summary_cell(s, "retrieval_num_f", s.retrieval_num_f, 1, 1) + " | | " +
          summary_cell(s, "retrieval_f_ratio", s.retrieval_f_ratio, 1, 3) + " | | | |\n";
  if (s.candidates > 1)
    md += "| oracle of " + std::to_string(s.candidates) + " candidates (picked by the ground truth: an upper bound) | " +
          summary_cell(s, "oracle_cd", s.oracle_cd, 100, 3) + " | | | | | | | | | |\n";
  if (s.has_retrieval)
    md += "| hybrid (generation or retrieved mesh, by the input cloud) | " + summary_cell(s, "hybrid_cd", s.hybrid_cd, 100, 3) +
          " | | | | | | | | | |\n";
  md += "\n";
  md += split_table(s);
  if (s.has_retrieval) md += paired_line(s.paired_retrieval) + "\n";
  if (s.has_retrieval)
    md += "The hybrid against retrieval: wins on " + std::to_string(s.paired_hybrid.wins) + " of " +
          std::to_string(s.paired_hybrid.shapes) + " shapes, CD difference " +
          format_interval(s.paired_hybrid.difference.mean, s.paired_hybrid.difference.lo, s.paired_hybrid.difference.hi, 100, 3) +
          " x10^-2 (paired); it kept the retrieved mesh for " + format_fixed(100 * s.hybrid_retrieved_share, 0) + "% of shapes.\n\n";
  if (s.has_retrieval)
    md += "Generations against their nearest training mesh: CD " + summary_cell(s, "nearest_train_cd", s.nearest_train_cd, 100, 3) +
          " x10^-2; an exact copy of those meshes would score " +
          summary_cell(s, "nearest_train_floor", s.nearest_train_floor, 100, 3) +
          " at the same sampling (fewer points than the metrics, so above their floor): near that, the model copied a "
          "training mesh.\n\n";
  md += std::to_string(s.samples) + " samples, " + std::to_string(s.decode_failures) + " decode failures, " +
        std::to_string(s.length_limited) + " without eos before the limit, " + std::to_string(s.not_encodable) +
        " ground truths not encodable. Brackets: 95% bootstrap intervals over samples (" +
        std::to_string(o.bootstrap.resamples) + " resamples, seed " + std::to_string(o.bootstrap.seed) +
        "). Condition accuracy: the share of samples whose generation is nearer its own ground truth than any other of the " +
        std::to_string(s.samples) + " (Chamfer on " + std::to_string(o.condition_samples) + " samples per mesh).\n";
  write_file_atomically(out / "summary.md", md);
  write_file_atomically(out / "report.html", report_html(s, o));
}

}  // namespace meshlm
