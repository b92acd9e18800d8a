#include "eval/summary_compare.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/error.hpp"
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

}  // namespace

std::string compare_evaluations(const std::vector<NamedEval>& evals) {
  std::ostringstream md;
  md << "| | samples | CD (x10^-2) | sampling floor CD | CD / floor | condition accuracy | NC | #F | F_Ratio | decode failures | "
        "no eos |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : evals) {
    const nlohmann::json s = read_summary(e.folder);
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
  md << "\nBrackets: 95% bootstrap intervals over samples. CD / floor: 1 is a perfect copy (the ground truth against a "
        "resampling of itself). A retrieval row: the training mesh whose cloud is nearest each evaluated cloud, the "
        "lookup table a model must beat.\n";
  return md.str();
}

}  // namespace meshlm
