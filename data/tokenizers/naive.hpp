// The paper's Baseline: every face as its three vertices, 9 tokens per face.
//
// Grammar: (x y z){3} repeated, one group of 9 per face, every token a
// coordinate in [0, bins). Roles: 4 + position within the face (4..12).
#pragma once

#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

class NaiveTokenizer : public Tokenizer {
 public:
  using Tokenizer::Tokenizer;
  std::string name() const override { return "naive"; }
  int alphabet_size() const override { return bins(); }
  int num_roles() const override { return 13; }
  Encoded encode(const QuantizedMesh& mesh) const override;
  QuantizedMesh decode(const std::vector<int>& tokens) const override;
  // Within a face the vertices ascend in sort order; each face's first vertex
  // is not before the previous face's; the end only after a whole face.
  std::unique_ptr<GrammarState> grammar() const override { return face_list_grammar(true); }

 protected:
  std::unique_ptr<GrammarState> face_list_grammar(bool sorted) const;
  // Emits the faces of `mesh` in its stored order, vertices as stored.
  Encoded encode_in_stored_order(const QuantizedMesh& mesh) const;
};

}  // namespace meshlm
