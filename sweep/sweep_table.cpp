#include "sweep/sweep_table.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/number_format.hpp"
#include "eval/bootstrap.hpp"

namespace meshlm {

namespace {

const char* const kHeader =
    "| Variant | CD (x10^-2) | ECD (x10^-2) | NC | #V | #F | V_Ratio | F_Ratio | S_Ratio | Perplexity | Condition accuracy "
    "| decode failures | train s | tokens/s | train peak MB |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";

// Blank instead of "n/a": a reference table simply lacks the column.
std::string cell(double v, int precision = 3) { return std::isfinite(v) ? format_fixed(v, precision) : ""; }

// The variant's mean with its interval when its summary had one.
std::string with_ci(const SweepRow& r, const std::string& name, double mean, double scale = 1, int precision = 3) {
  const auto it = r.ci.find(name);
  if (it == r.ci.end()) return format_fixed(mean * scale, precision);
  return format_interval(mean, it->second.first, it->second.second, scale, precision);
}

struct Compared {
  const char* name;
  const char* label;
  double SweepRow::*mean;
  double scale;
  bool lower_is_better;
};

// Pairs of variants evaluated on the same data whose intervals do not
// overlap, for the metrics that rank generations.
std::string separated_differences(const std::vector<SweepRow>& rows) {
  const Compared metrics[] = {{"cd", "CD", &SweepRow::cd, 100, true},
                              {"condition_accuracy", "condition accuracy", &SweepRow::condition_accuracy, 1, false},
                              {"nc", "NC", &SweepRow::nc, 1, false},
                              {"f_ratio", "F_Ratio", &SweepRow::f_ratio, 1, false}};
  std::ostringstream out;
  long pairs = 0;
  for (const auto& m : metrics) {
    std::vector<std::string> found;
    for (std::size_t i = 0; i < rows.size(); ++i)
      for (std::size_t j = i + 1; j < rows.size(); ++j) {
        const SweepRow &a = rows[i], &b = rows[j];
        if (!a.ok || !b.ok || a.eval_data != b.eval_data || a.faces_scale != b.faces_scale) continue;
        const auto ia = a.ci.find(m.name), ib = b.ci.find(m.name);
        if (ia == a.ci.end() || ib == b.ci.end()) continue;
        ++pairs;
        if (!intervals_separate({a.*m.mean, ia->second.first, ia->second.second, a.samples},
                                {b.*m.mean, ib->second.first, ib->second.second, b.samples}))
          continue;
        const bool a_first = m.lower_is_better ? a.*m.mean < b.*m.mean : a.*m.mean > b.*m.mean;
        const SweepRow &better = a_first ? a : b, &worse = a_first ? b : a;
        found.push_back(better.name + " " + format_fixed(better.*m.mean * m.scale) + " vs " + worse.name + " " +
                        format_fixed(worse.*m.mean * m.scale));
      }
    if (found.empty()) continue;
    out << "- " << m.label << ": ";
    for (std::size_t k = 0; k < found.size(); ++k) out << (k ? "; " : "") << found[k];
    out << "\n";
  }
  if (pairs == 0) return "";
  const std::string listed = out.str();
  return "\nDifferences larger than their intervals (95% bootstrap intervals that do not overlap, between variants "
         "evaluated on the same data; better first)" +
         std::string(listed.empty() ? ": none; every other difference in the table is within the noise.\n"
                                    : "; every difference not listed is within the noise:\n" + listed);
}

// (printed cells, the variants that print them) for every distinct non-empty
// `cells_of(row)`, in the order they first appear.
template <typename F>
std::vector<std::pair<std::string, std::string>> merged_rows(const std::vector<SweepRow>& rows, F&& cells_of) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const auto& r : rows) {
    const std::string cells = cells_of(r);
    if (cells.empty()) continue;
    auto it = std::find_if(out.begin(), out.end(), [&](const auto& f) { return f.first == cells; });
    if (it == out.end()) out.push_back({cells, r.name});
    else it->second += ", " + r.name;
  }
  return out;
}

std::string bound(const SweepRow& r, const std::string& name, int which) {
  const auto it = r.ci.find(name);
  if (it == r.ci.end()) return "";
  return format_fixed(which == 0 ? it->second.first : it->second.second, 6);
}

}  // namespace

std::string sweep_table_markdown(const std::vector<SweepRow>& rows, const SweepReference& reference) {
  std::ostringstream md;
  md << kHeader;
  for (const auto& r : rows) {
    if (!r.ok) {
      md << "| " << r.name << " | " << r.error << " | | | | | | | | | | | | | |\n";
      continue;
    }
    md << "| " << r.name << " | " << with_ci(r, "cd", r.cd, 100) << " | " << with_ci(r, "ecd", r.ecd, 100) << " | "
       << with_ci(r, "nc", r.nc) << " | " << with_ci(r, "num_v", r.num_v, 1, 1) << " | "
       << with_ci(r, "num_f", r.num_f, 1, 1) << " | " << with_ci(r, "v_ratio", r.v_ratio) << " | "
       << with_ci(r, "f_ratio", r.f_ratio) << " | " << with_ci(r, "s_ratio", r.s_ratio) << " | "
       << format_fixed(r.perplexity) << " | " << with_ci(r, "condition_accuracy", r.condition_accuracy) << " | "
       << r.decode_failures << "/" << r.samples << " | "
       << format_fixed(r.train_seconds, 0) << " | " << format_fixed(r.tokens_per_s, 0) << " | "
       << format_fixed(r.train_peak_mb, 0) << " |\n";
  }
  // Variants evaluated on the same meshes with the same samples share a floor
  // (and a retrieval result); rows are merged by their printed values.
  const auto floors = merged_rows(rows, [](const SweepRow& r) {
    return r.ok ? format_fixed(r.floor_cd * 100) + " | " + format_fixed(r.floor_ecd * 100) + " | " + format_fixed(r.floor_nc)
                : std::string();
  });
  for (const auto& f : floors)
    md << "| sampling floor (ground truth vs itself" << (floors.size() > 1 ? ": " + f.second : "") << ") | " << f.first
       << " | | | | | | | | | | | |\n";
  // The lookup table beside the models.
  const auto lookups = merged_rows(rows, [](const SweepRow& r) {
    if (!r.ok || !r.has_retrieval) return std::string();
    return with_ci(r, "retrieval_cd", r.retrieval_cd, 100) + " | " + with_ci(r, "retrieval_ecd", r.retrieval_ecd, 100) + " | " +
           with_ci(r, "retrieval_nc", r.retrieval_nc) + " | | " + with_ci(r, "retrieval_num_f", r.retrieval_num_f, 1, 1) +
           " | | " + with_ci(r, "retrieval_f_ratio", r.retrieval_f_ratio);
  });
  for (const auto& l : lookups)
    md << "| retrieval (nearest training cloud" << (lookups.size() > 1 ? ": " + l.second : "") << ") | " << l.first
       << " | | | | | | | |\n";
  for (const auto& r : reference.rows)
    md << "| *reference:* " << r.name << " | " << cell(r.cd) << " | " << cell(r.ecd) << " | " << cell(r.nc) << " | "
       << cell(r.num_v, 1) << " | " << cell(r.num_f, 1) << " | " << cell(r.v_ratio) << " | " << cell(r.f_ratio) << " | "
       << cell(r.s_ratio) << " | " << cell(r.perplexity) << " | | | | | |\n";
  if (!reference.rows.empty()) md << "\nReference rows: " << reference.source << "\n";
  md << separated_differences(rows);
  return md.str();
}

std::string sweep_table_csv(const std::vector<SweepRow>& rows) {
  std::ostringstream csv;
  csv << "variant,run,cd,ecd,nc,num_v,num_f,v_ratio,f_ratio,s_ratio,perplexity,decode_failures,samples,train_seconds,"
         "tokens_per_s,train_peak_mb,eval_seconds,eval_peak_mb,floor_cd,floor_ecd,floor_nc,condition_accuracy,cd_lo,cd_hi,"
         "condition_accuracy_lo,condition_accuracy_hi,retrieval_cd,retrieval_f_ratio,error\n";
  for (const auto& r : rows) {
    csv << r.name << "," << r.run << "," << format_fixed(r.cd, 6) << "," << format_fixed(r.ecd, 6) << ","
        << format_fixed(r.nc, 6) << "," << format_fixed(r.num_v, 2) << "," << format_fixed(r.num_f, 2) << ","
        << format_fixed(r.v_ratio, 4) << "," << format_fixed(r.f_ratio, 4) << "," << format_fixed(r.s_ratio, 4) << ","
        << format_fixed(r.perplexity, 4) << "," << r.decode_failures << "," << r.samples << ","
        << format_fixed(r.train_seconds, 1) << "," << format_fixed(r.tokens_per_s, 1) << ","
        << format_fixed(r.train_peak_mb, 0) << "," << format_fixed(r.eval_seconds, 1) << ","
        << format_fixed(r.eval_peak_mb, 0) << "," << format_fixed(r.floor_cd, 6) << "," << format_fixed(r.floor_ecd, 6)
        << "," << format_fixed(r.floor_nc, 6) << "," << format_fixed(r.condition_accuracy, 4) << ","
        << bound(r, "cd", 0) << "," << bound(r, "cd", 1) << "," << bound(r, "condition_accuracy", 0) << ","
        << bound(r, "condition_accuracy", 1) << "," << (r.has_retrieval ? format_fixed(r.retrieval_cd, 6) : "") << ","
        << (r.has_retrieval ? format_fixed(r.retrieval_f_ratio, 4) : "") << ",\"" << r.error << "\"\n";
  }
  return csv.str();
}

}  // namespace meshlm
