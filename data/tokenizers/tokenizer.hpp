// One interface for every tokenization of a mesh, and the registry by name.
//
// Token values are the raw alphabet: coordinates 0..bins-1, then each
// method's special tokens from `bins` on ('&' = bins for all strip methods).
// The model shifts all of them by 3 (0 bos, 1 eos, 2 pad), as the reference.
// Roles are per-token ids for the model's role embedding, in the same id space
// as the reference's face_ids (0 bos, 1 eos, 2 pad, 3 '&', from 4 per method).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "data/mesh/mesh.hpp"
#include "data/mesh/sort.hpp"

namespace meshlm {

// The most raw tokens a tokenizer may have: the model's embedding and LM
// head hold a row per token (2^24 rows of a 768-wide model are 48 GB), and
// token ids stay exact in float32 below it.
constexpr int kMaxAlphabetSize = 1 << 24;

struct TokenizerOptions {
  int bins = 128;
  AxisOrder axes = kReferenceAxisOrder;
  // Largest vertex count polygen_amt can index (its vocabulary grows with it).
  int max_vertices = 4096;
  // bpt's choices (bpt.hpp; bench/bpt_choices measures them): cells per axis
  // of a block, how the next patch centre is chosen (kRingMostFaces: the
  // previous ring's vertex with the most faces left, else kMostFaces'
  // choice), whether fans follow the faces' orientation (and keep it).
  int bpt_block = 16;
  enum class BptCentre { kMostFaces, kRingMostFaces, kLowest } bpt_centre = BptCentre::kRingMostFaces;
  bool bpt_oriented = true;
  // bpt: how many recently written vertices a reference token can name (0:
  // none). A vertex in another block than the current one costs a block and
  // an offset token, or one reference when it was written recently.
  int bpt_refs = 32;
  // edgebreaker (edgebreaker.hpp): how many border places an S label can
  // reach in either direction; a tip further away is written as a vertex.
  // Its vertices use bpt_block's blocks.
  int edgebreaker_reach = 32;
};

struct Encoded {
  std::vector<int> tokens;
  std::vector<int> roles;  // same length as tokens
};

// What may come next while a sequence is generated: the masks that keep a
// sampler inside the tokenizer's grammar. Any sequence built only from
// allowed tokens and ended where `can_end()` holds decodes without error.
class GrammarState {
 public:
  virtual ~GrammarState() = default;
  // allowed[t] for every raw token t in [0, alphabet_size()); resized here.
  virtual void allowed(std::vector<char>* allowed) const = 0;
  // Whether the sequence may end (eos) here.
  virtual bool can_end() const = 0;
  // The role id `token` gets when appended here (an allowed token).
  virtual int role_of(int token) const = 0;
  // Consumes one token; throws Error when the token is not allowed.
  virtual void advance(int token) = 0;
  virtual std::unique_ptr<GrammarState> clone() const = 0;
};

class Tokenizer {
 public:
  explicit Tokenizer(const TokenizerOptions& options) : options_(options) {}
  virtual ~Tokenizer() = default;

  virtual std::string name() const = 0;
  // Size of the raw alphabet: every token is in [0, alphabet_size()).
  virtual int alphabet_size() const = 0;
  // Number of role ids, including the 4 shared ones (bos, eos, pad, '&').
  virtual int num_roles() const = 0;

  // `mesh` is a cleaned quantized mesh in file order (see clean()); sorted
  // methods sort it themselves, `unsort` keeps the file order.
  virtual Encoded encode(const QuantizedMesh& mesh) const = 0;

  // The mesh a token sequence describes, vertices merged by coordinates and
  // cleaned. Throws DecodeError (position and reason) for any sequence that
  // the method's grammar does not accept; never reads out of bounds.
  virtual QuantizedMesh decode(const std::vector<int>& tokens) const = 0;

  // A fresh grammar state at the start of a sequence.
  virtual std::unique_ptr<GrammarState> grammar() const = 0;

  const TokenizerOptions& options() const { return options_; }
  int bins() const { return options_.bins; }

 private:
  TokenizerOptions options_;
};

// Names accepted by make_tokenizer: the paper's Table 1 order, then the
// compressive tokenizers that followed it.
const std::vector<std::string>& tokenizer_names();
// The names joined by `separator`, for help texts and error messages.
std::string joined_tokenizer_names(const std::string& separator);

// bpt's centre rules by their config names (most_faces, ring_most_faces,
// lowest); throws Error listing them for another name.
TokenizerOptions::BptCentre parse_bpt_centre(const std::string& name);
// The config name of a rule (its inverse).
std::string bpt_centre_name(TokenizerOptions::BptCentre rule);

// Throws Error listing the valid names when `name` is unknown.
std::unique_ptr<Tokenizer> make_tokenizer(const std::string& name, const TokenizerOptions& options = {});

}  // namespace meshlm
