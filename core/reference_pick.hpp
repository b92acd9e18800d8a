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

// How eval shows the retrieved mesh and the reference (`eval
// --retrieval-fit`, a sweep's `eval: retrieval_fit:`): "none", as stored;
// "stretch", stretched per axis toward the shape's input cloud
// (eval/stretch_fit.hpp).
inline constexpr const char* kRetrievalFits = "none or stretch";

inline bool is_retrieval_fit(const std::string& fit) { return fit == "none" || fit == "stretch"; }

}  // namespace meshlm
