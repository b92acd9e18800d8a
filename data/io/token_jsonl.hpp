// The tokens.jsonl format: one JSON object per mesh per line.
//
//   {"name": "chair.obj", "vertices": 120, "faces": 200, "tokens": [...],
//    "s_ratio": 0.51, "roundtrip": true}
//
// `meshlm tokenize --method all` adds "method". Readers need only "name" and
// "tokens"; other keys are ignored.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace meshlm {

struct TokenRecord {
  std::string name;
  std::string method;  // empty: not written
  long vertices = 0;
  long faces = 0;
  std::vector<int> tokens;
  double s_ratio = 0;
  bool roundtrip = false;
};

std::string to_jsonl_line(const TokenRecord& record);

// Calls `on_record(line_number, record)` for each line (1-based); blank lines
// are skipped. Throws Error naming the file and line for malformed JSON or a
// missing / mistyped "name" or "tokens".
void read_token_jsonl(const std::string& path, const std::function<void(std::size_t, const TokenRecord&)>& on_record);

}  // namespace meshlm
