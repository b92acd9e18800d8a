#include "data/io/token_jsonl.hpp"

#include <fstream>
#include <nlohmann/json.hpp>

#include "core/error.hpp"

namespace meshlm {

std::string to_jsonl_line(const TokenRecord& r) {
  nlohmann::ordered_json j;
  j["name"] = r.name;
  if (!r.method.empty()) j["method"] = r.method;
  j["vertices"] = r.vertices;
  j["faces"] = r.faces;
  j["tokens"] = r.tokens;
  j["s_ratio"] = r.s_ratio;
  j["roundtrip"] = r.roundtrip;
  return j.dump();
}

void read_token_jsonl(const std::string& path, const std::function<void(std::size_t, const TokenRecord&)>& on_record) {
  std::ifstream in(path);
  MESHLM_CHECK(in.good(), path << ": cannot open for reading");
  std::string line;
  std::size_t number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(line);
    } catch (const nlohmann::json::exception& e) {
      MESHLM_FAIL(path << ":" << number << ": not valid JSON: " << e.what());
    }
    MESHLM_CHECK(j.is_object(), path << ":" << number << ": expected a JSON object");
    MESHLM_CHECK(j.contains("name") && j["name"].is_string(), path << ":" << number << ": missing string \"name\"");
    MESHLM_CHECK(j.contains("tokens") && j["tokens"].is_array(), path << ":" << number << ": missing array \"tokens\"");
    TokenRecord r;
    r.name = j["name"].get<std::string>();
    r.tokens.reserve(j["tokens"].size());
    for (std::size_t k = 0; k < j["tokens"].size(); ++k) {
      const auto& t = j["tokens"][k];
      MESHLM_CHECK(t.is_number_integer(), path << ":" << number << ": tokens[" << k << "] is not an integer");
      const long long v = t.get<long long>();
      MESHLM_CHECK(v >= -(1LL << 31) && v < (1LL << 31), path << ":" << number << ": tokens[" << k << "] = " << v << " is out of range");
      r.tokens.push_back(static_cast<int>(v));
    }
    if (j.contains("method") && j["method"].is_string()) r.method = j["method"].get<std::string>();
    on_record(number, r);
  }
}

}  // namespace meshlm
