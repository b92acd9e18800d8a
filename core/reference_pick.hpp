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
// (eval/stretch_fit.hpp); "stretch-snap", stretched and then its vertices
// far from the cloud moved onto it (eval/snap_fit.hpp).
inline constexpr const char* kRetrievalFits = "none, stretch or stretch-snap";

inline bool is_retrieval_fit(const std::string& fit) { return fit == "none" || fit == "stretch" || fit == "stretch-snap"; }

// What a fit did to the retrieved mesh, for the reports ("" for none).
inline std::string retrieval_fit_phrase(const std::string& fit) {
  if (fit == "stretch") return "stretched per axis to the input cloud";
  if (fit == "stretch-snap") return "stretched per axis to the input cloud, its vertices far from the cloud moved onto it";
  return "";
}

}  // namespace meshlm
