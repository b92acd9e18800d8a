// Which training mesh a model.reference model edits at evaluation
// (`eval --reference`, a sweep's `eval: reference:`), named once here for
// both: "nearest" (the retrieval baseline's pick), "random" (a seeded random
// other training mesh: does the model read its reference?) and "self" (the
// shape's own training record, for training shapes: does it copy at all?).
#pragma once

#include <string>

namespace meshlm {

inline constexpr const char* kReferencePicks = "nearest, random or self";

inline bool is_reference_pick(const std::string& pick) {
  return pick == "nearest" || pick == "random" || pick == "self";
}

}  // namespace meshlm
