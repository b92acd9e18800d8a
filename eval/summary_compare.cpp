#include "eval/summary_compare.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/csv_table.hpp"
#include "core/error.hpp"
#include "eval/bootstrap.hpp"
#include "core/number_format.hpp"

namespace meshlm {

namespace {

double number(const nlohmann::json& j, const std::string& key) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// "mean [lo, hi]" of `mean` with the interval ci95[key], times `scale`.
std::string cell_of(const nlohmann::json& s, double mean, const std::string& key, double scale = 1, int precision = 3) {
  double lo = std::nan(""), hi = std::nan("");
  if (s.contains("ci95") && s["ci95"].contains(key) && s["ci95"][key].is_array() && s["ci95"][key].size() == 2) {
    const auto& pair = s["ci95"][key];
    lo = pair[0].is_number() ? pair[0].get<double>() : std::nan("");
    hi = pair[1].is_number() ? pair[1].get<double>() : std::nan("");
  }
  return format_interval(mean, lo, hi, scale, precision);
}

// The same for summary key `key`.
std::string cell(const nlohmann::json& s, const std::string& key, double scale = 1, int precision = 3) {
  return cell_of(s, number(s, key), key, scale, precision);
}

nlohmann::json read_summary(const std::string& folder) {
  const std::filesystem::path path = std::filesystem::path(folder) / "summary.json";
  std::ifstream in(path);
  MESHLM_CHECK(in.good(), path.string() << ": cannot read (not an eval output folder?)");
  const nlohmann::json j = nlohmann::json::parse(in, nullptr, false);
  MESHLM_CHECK(!j.is_discarded() && j.is_object() && j.contains("cd"), path.string() << ": not a meshlm eval summary");
  return j;
}

// Per-shape CD of an eval folder's samples.csv (NaN where the generation did
// not decode), with the uids that pair it with another folder's.
struct PerShape {
  std::vector<std::string> uids;
  std::vector<double> cd;
};

PerShape per_shape_cd(const std::string& folder) {
  PerShape p;
  const std::filesystem::path path = std::filesystem::path(folder) / "samples.csv";
  if (!std::filesystem::exists(path)) return p;  // a summary kept without its rows: nothing to pair
  const CsvTable t = CsvTable::from_file(path.string());
  for (std::size_t i = 0; i < t.rows(); ++i) {
    p.uids.push_back(t.at(i, "uid"));
    p.cd.push_back(t.at(i, "decoded") == "1" ? t.number(i, "cd") : std::nan(""));
  }
  return p;
}

std::string paired_cell(const PairedDifference& p) {
  return std::to_string(p.wins) + " of " + std::to_string(p.shapes) + " | " +
         format_interval(p.difference.mean, p.difference.lo, p.difference.hi, 100) + " | " + std::to_string(p.difference.n);
}

// CD's two directions and the connectivity shares, for the generations and
// (where there is one) the retrieval row.
std::string split_table(const std::vector<NamedEval>& evals, const std::vector<nlohmann::json>& summaries) {
  std::ostringstream md;
  md << "\n| | CD generation -> truth, strays (x10^-2) | CD truth -> generation, missing (x10^-2) | boundary edges | "
        "near misses | median V/F |\n|---|---|---|---|---|---|\n";
  bool any = false;
  for (std::size_t i = 0; i < evals.size(); ++i) {
    const nlohmann::json& s = summaries[i];
    if (!s.contains("cd_precision")) continue;  // written before the split existed
    any = true;
    const nlohmann::json c = s.value("connectivity", nlohmann::json::object());
    md << "| " << evals[i].name << " | " << cell(s, "cd_precision", 100) << " | " << cell(s, "cd_completeness", 100) << " | "
       << cell_of(s, number(c, "boundary_edges"), "boundary_edges") << " | " << cell_of(s, number(c, "near_misses"), "near_misses")
       << " | " << format_fixed(number(c, "median_v_per_f"), 2) << " |\n";
    if (s.contains("retrieval") && s["retrieval"].is_object()) {
      const nlohmann::json& r = s["retrieval"];
      md << "| " << evals[i].name << ": retrieval | " << cell_of(s, number(r, "cd_precision"), "retrieval_cd_precision", 100)
         << " | " << cell_of(s, number(r, "cd_completeness"), "retrieval_cd_completeness", 100) << " | "
         << cell_of(s, number(r, "boundary_edges"), "retrieval_boundary_edges") << " | "
         << cell_of(s, number(r, "near_misses"), "retrieval_near_misses") << " | |\n";
    }
    md << "| " << evals[i].name << ": ground truth | | | " << cell_of(s, number(c, "gt_boundary_edges"), "gt_boundary_edges")
       << " | " << cell_of(s, number(c, "gt_near_misses"), "gt_near_misses") << " | "
       << format_fixed(number(c, "gt_median_v_per_f"), 2) << " |\n";
  }
  return any ? md.str() : "";
}

// model.reference rows: how far each generation lies from the mesh it edited,
// against a copy of that mesh (ratio 1: it copied).
std::string reference_table(const std::vector<NamedEval>& evals, const std::vector<nlohmann::json>& summaries) {
  std::ostringstream md;
  md << "\n| | references | generation to reference (x10^-2) | a copy of it (x10^-2) | per-shape ratio |\n|---|---|---|---|---|\n";
  bool any = false;
  for (std::size_t i = 0; i < evals.size(); ++i) {
    const nlohmann::json& s = summaries[i];
    if (!s.contains("reference") || !s["reference"].is_object()) continue;
    const nlohmann::json& r = s["reference"];
    md << "| " << evals[i].name << " | " << r.value("pick", std::string()) << " | " << cell_of(s, number(r, "cd"), "reference_cd", 100)
       << " | " << cell_of(s, number(r, "floor"), "reference_floor", 100) << " | " << cell_of(s, number(r, "ratio"), "reference_ratio")
       << " |\n";
    any = true;
  }
  return any ? md.str() : "";
}

// Per shape, each row against its retrieval row and against the first row
// (when they evaluated the same shapes), paired.
std::string paired_table(const std::vector<NamedEval>& evals, const std::vector<nlohmann::json>& summaries) {
  std::ostringstream md;
  md << "\n| | against | wins | CD difference (x10^-2, paired) | shapes paired |\n|---|---|---|---|---|\n";
  bool any = false;
  std::vector<PerShape> shapes;
  for (const auto& e : evals) shapes.push_back(per_shape_cd(e.folder));
  for (std::size_t i = 0; i < evals.size(); ++i) {
    const nlohmann::json& s = summaries[i];
    if (s.contains("retrieval") && s["retrieval"].is_object() && s["retrieval"].contains("paired")) {
      const nlohmann::json& p = s["retrieval"]["paired"];
      PairedDifference d;
      d.wins = p.value("wins", 0L);
      d.shapes = p.value("shapes", 0L);
      d.difference.mean = number(p, "cd_difference");
      d.difference.n = p.value("n", 0L);
      if (p.contains("ci95") && p["ci95"].is_array() && p["ci95"].size() == 2) {
        d.difference.lo = p["ci95"][0].is_number() ? p["ci95"][0].get<double>() : std::nan("");
        d.difference.hi = p["ci95"][1].is_number() ? p["ci95"][1].get<double>() : std::nan("");
      }
      md << "| " << evals[i].name << " | its retrieval | " << paired_cell(d) << " |\n";
      any = true;
    }
    if (i == 0) continue;
    if (shapes[i].uids.empty() || shapes[i].uids != shapes[0].uids) {
      md << "| " << evals[i].name << " | " << evals[0].name << " | not paired: "
         << (shapes[i].uids.empty() || shapes[0].uids.empty() ? "no samples.csv" : "other shapes") << " | | |\n";
      continue;
    }
    md << "| " << evals[i].name << " | " << evals[0].name << " | " << paired_cell(paired_difference(shapes[i].cd, shapes[0].cd))
       << " |\n";
    any = true;
  }
  return any ? md.str() : "";
}

}  // namespace

std::string compare_evaluations(const std::vector<NamedEval>& evals) {
  std::ostringstream md;
  md << "| | samples | CD (x10^-2) | sampling floor CD | CD / floor | condition accuracy | NC | #F | F_Ratio | decode failures | "
        "no eos |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  std::vector<nlohmann::json> summaries;
  for (const auto& e : evals) {
    const nlohmann::json s = read_summary(e.folder);
    summaries.push_back(s);
    const double floor_cd = s.contains("sampling_floor") ? number(s["sampling_floor"], "cd") : std::nan("");
    md << "| " << e.name << " | " << s.value("samples", 0L) << " | " << cell(s, "cd", 100) << " | "
       << format_fixed(floor_cd * 100) << " | " << format_fixed(number(s, "cd") / floor_cd, 2) << " | "
       << cell(s, "condition_accuracy") << " | " << cell(s, "nc") << " | " << cell(s, "num_f", 1, 1) << " | "
       << cell(s, "f_ratio") << " | " << s.value("decode_failures", 0L) << " | " << s.value("length_limited", 0L) << " |\n";
    if (s.contains("retrieval") && s["retrieval"].is_object()) {
      const nlohmann::json& r = s["retrieval"];
      md << "| " << e.name << ": retrieval | " << s.value("samples", 0L) << " | " << cell_of(s, number(r, "cd"), "retrieval_cd", 100)
         << " | " << format_fixed(floor_cd * 100) << " | " << format_fixed(number(r, "cd") / floor_cd, 2) << " | | "
         << cell_of(s, number(r, "nc"), "retrieval_nc") << " | " << cell_of(s, number(r, "num_f"), "retrieval_num_f", 1, 1)
         << " | " << cell_of(s, number(r, "f_ratio"), "retrieval_f_ratio") << " | | |\n";
    }
  }
  md << split_table(evals, summaries) << reference_table(evals, summaries) << paired_table(evals, summaries);
  md << "\nBrackets: 95% bootstrap intervals over samples. CD / floor: 1 is a perfect copy (the ground truth against a "
        "resampling of itself). A retrieval row: the training mesh whose cloud is nearest each evaluated cloud, the "
        "lookup table a model must beat. Paired rows: per shape, CD of the row minus CD of what it is against (negative: the "
        "row is nearer), the percentile bootstrap over the shapes both have; wins count the shapes where the row is "
        "nearer, a shape the other leaves without a mesh included.\n";
  return md.str();
}

}  // namespace meshlm
