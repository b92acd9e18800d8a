#include "model/model_config.hpp"

#include "core/error.hpp"
#include "core/settings_table.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

ModelConfig ModelConfig::read(ConfigReader r) {
  ModelConfig c;
  read_settings(r, [&](auto&& f) { for_each_setting(c, f); });
  c.validate();
  return c;
}

ModelConfig ModelConfig::from_file(const std::string& path) {
  ConfigReader r = ConfigReader::from_file(path);
  ModelConfig c = read(r.child("model"));
  r.finish();
  return c;
}

std::string ModelConfig::to_yaml() const {
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "model" << YAML::Value << YAML::BeginMap;
  emit_settings(out, [&](auto&& f) { for_each_setting(*this, f); });
  out << YAML::EndMap << YAML::EndMap;
  return out.c_str();
}

ModelConfig ModelConfig::from_yaml_text(const std::string& text, const std::string& source) {
  ConfigReader r = ConfigReader::from_string(text, source);
  ModelConfig c = read(r.child("model"));
  r.finish();
  return c;
}

ModelConfig ModelConfig::from_model_file_text(const std::string& text, const std::string& source) {
  ConfigReader r = ConfigReader::from_string(text, source);
  ConfigReader model = r.child("model");
  const bool before_bpt_block = !model.has("bpt_block");
  ModelConfig c = read(model);
  r.finish();
  if (before_bpt_block) {
    c.bpt_refs = 0;
    c.bpt_centre = "most_faces";
  }
  return c;
}

void ModelConfig::validate() const {
  auto positive = [](int v, const char* key) { MESHLM_CHECK(v > 0, "model." << key << " must be positive, got " << v); };
  positive(decoder.layers, "decoder.layers");
  positive(decoder.hidden, "decoder.hidden");
  positive(decoder.heads, "decoder.heads");
  positive(decoder.ffn, "decoder.ffn");
  auto not_negative = [](int v, const char* key) { MESHLM_CHECK(v >= 0, "model." << key << " must not be negative, got " << v); };
  MESHLM_CHECK(decoder.hidden % decoder.heads == 0,
               "model.decoder.hidden (" << decoder.hidden << ") must be a multiple of model.decoder.heads (" << decoder.heads << ")");
  positive(encoder.width, "encoder.width");
  positive(encoder.heads, "encoder.heads");
  not_negative(encoder.encoder_layers, "encoder.encoder_layers");
  not_negative(encoder.decoder_layers, "encoder.decoder_layers");
  not_negative(encoder.num_freqs, "encoder.num_freqs");
  MESHLM_CHECK(encoder.width % encoder.heads == 0,
               "model.encoder.width (" << encoder.width << ") must be a multiple of model.encoder.heads (" << encoder.heads << ")");
  positive(encoder.num_latents, "encoder.num_latents");
  positive(encoder.embed_dim, "encoder.embed_dim");
  MESHLM_CHECK(decoder.attention == "fused" || decoder.attention == "reference",
               "model.decoder.attention must be fused or reference, got '" << decoder.attention << "'");
  MESHLM_CHECK(decoder.dropout >= 0 && decoder.dropout < 1, "model.decoder.dropout must be in [0, 1)");
  MESHLM_CHECK(decoder.attention_dropout >= 0 && decoder.attention_dropout < 1,
               "model.decoder.attention_dropout must be in [0, 1)");
  MESHLM_CHECK(max_seq_ratio > 0 && max_seq_ratio <= 1.5, "model.max_seq_ratio must be in (0, 1.5]");
  positive(max_faces, "max_faces");
  // max_positions() is int arithmetic: refuse what would wrap it.
  MESHLM_CHECK(reference == "none" || reference == "nearest",
               "model.reference must be none or nearest, got '" << reference << "'");
  MESHLM_CHECK(!reference_aligned || has_reference(), "model.reference_aligned needs model.reference: nearest");
  MESHLM_CHECK(reference_lead == 0 || (reference_aligned && reference_lead == 1),
               "model.reference_lead must be 0, or 1 with model.reference_aligned: true, got " << reference_lead);
  MESHLM_CHECK(static_cast<double>(max_faces) * 18 * max_seq_ratio + cond_length() + 8 < (1 << 30),
               "model.max_faces (" << max_faces << ") and model.encoder.num_latents (" << encoder.num_latents
                                   << ") make more positions than a model can hold");
  MESHLM_CHECK(face_count_noise >= 0, "model.face_count_noise must not be negative, got " << face_count_noise);
  MESHLM_CHECK(face_count_drop_prob >= 0 && face_count_drop_prob <= 1, "model.face_count_drop_prob must be in [0, 1]");
  positive(bins, "bins");
  positive(bpt_block, "bpt_block");
  positive(edgebreaker_reach, "edgebreaker_reach");
  MESHLM_CHECK(bpt_refs >= 0, "model.bpt_refs must not be negative, got " << bpt_refs);
  try {
    parse_bpt_centre(bpt_centre);
  } catch (const Error& e) {
    MESHLM_FAIL("model.bpt_centre: " << e.what());
  }
  make_tokenizer(tokenizer, tokenizer_options());  // throws for an unknown name
}

TokenizerOptions ModelConfig::tokenizer_options() const {
  TokenizerOptions o;
  o.bins = bins;
  o.bpt_block = bpt_block;
  o.bpt_refs = bpt_refs;
  o.bpt_centre = parse_bpt_centre(bpt_centre);
  o.edgebreaker_reach = edgebreaker_reach;
  return o;
}

LoaderConfig ModelConfig::loader_settings() const {
  LoaderConfig c;
  c.tokenizer = tokenizer;
  c.tokenizer_options = tokenizer_options();
  c.prefix_tokens = prefix_length();
  c.max_tokens = max_mesh_tokens() - 2;  // bos and eos take two positions
  c.reference = has_reference();
  return c;
}

}  // namespace meshlm
