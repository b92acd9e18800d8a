#include "model/model_config.hpp"

#include "core/error.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm {

ModelConfig ModelConfig::read(ConfigReader r) {
  ModelConfig c;
  ConfigReader d = r.child("decoder");
  c.decoder.layers = d.get("layers", c.decoder.layers);
  c.decoder.hidden = d.get("hidden", c.decoder.hidden);
  c.decoder.heads = d.get("heads", c.decoder.heads);
  c.decoder.ffn = d.get("ffn", c.decoder.ffn);
  c.decoder.pre_layer_norm = d.get("pre_layer_norm", c.decoder.pre_layer_norm);
  c.decoder.dropout = d.get("dropout", c.decoder.dropout);
  c.decoder.attention_dropout = d.get("attention_dropout", c.decoder.attention_dropout);
  c.decoder.attention = d.get("attention", c.decoder.attention);
  ConfigReader e = r.child("encoder");
  c.encoder.width = e.get("width", c.encoder.width);
  c.encoder.heads = e.get("heads", c.encoder.heads);
  c.encoder.num_latents = e.get("num_latents", c.encoder.num_latents);
  c.encoder.encoder_layers = e.get("encoder_layers", c.encoder.encoder_layers);
  c.encoder.decoder_layers = e.get("decoder_layers", c.encoder.decoder_layers);
  c.encoder.embed_dim = e.get("embed_dim", c.encoder.embed_dim);
  c.encoder.num_freqs = e.get("num_freqs", c.encoder.num_freqs);
  c.encoder.include_pi = e.get("include_pi", c.encoder.include_pi);
  c.encoder.qkv_bias = e.get("qkv_bias", c.encoder.qkv_bias);
  c.encoder.point_queries = e.get("point_queries", c.encoder.point_queries);
  c.encoder.trainable = e.get("trainable", c.encoder.trainable);
  c.encoder.occupancy_decoder = e.get("occupancy_decoder", c.encoder.occupancy_decoder);
  c.encoder.init = e.get("init", c.encoder.init);
  c.tokenizer = r.get("tokenizer", c.tokenizer);
  c.bins = r.get("bins", c.bins);
  c.bpt_block = r.get("bpt_block", c.bpt_block);
  c.bpt_refs = r.get("bpt_refs", c.bpt_refs);
  c.bpt_centre = r.get("bpt_centre", c.bpt_centre);
  c.edgebreaker_reach = r.get("edgebreaker_reach", c.edgebreaker_reach);
  c.max_faces = r.get("max_faces", c.max_faces);
  c.max_seq_ratio = r.get("max_seq_ratio", c.max_seq_ratio);
  c.face_count_condition = r.get("face_count_condition", c.face_count_condition);
  c.face_count_drop_prob = r.get("face_count_drop_prob", c.face_count_drop_prob);
  c.face_count_noise = r.get("face_count_noise", c.face_count_noise);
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
  out << YAML::Key << "tokenizer" << YAML::Value << tokenizer << YAML::Key << "bins" << YAML::Value << bins;
  out << YAML::Key << "bpt_block" << YAML::Value << bpt_block << YAML::Key << "bpt_refs" << YAML::Value << bpt_refs;
  out << YAML::Key << "bpt_centre" << YAML::Value << bpt_centre;
  out << YAML::Key << "edgebreaker_reach" << YAML::Value << edgebreaker_reach;
  out << YAML::Key << "max_faces" << YAML::Value << max_faces << YAML::Key << "max_seq_ratio" << YAML::Value << max_seq_ratio;
  out << YAML::Key << "face_count_condition" << YAML::Value << face_count_condition;
  out << YAML::Key << "face_count_drop_prob" << YAML::Value << face_count_drop_prob;
  out << YAML::Key << "face_count_noise" << YAML::Value << face_count_noise;
  out << YAML::Key << "decoder" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "layers" << YAML::Value << decoder.layers << YAML::Key << "hidden" << YAML::Value << decoder.hidden;
  out << YAML::Key << "heads" << YAML::Value << decoder.heads << YAML::Key << "ffn" << YAML::Value << decoder.ffn;
  out << YAML::Key << "pre_layer_norm" << YAML::Value << decoder.pre_layer_norm;
  out << YAML::Key << "dropout" << YAML::Value << decoder.dropout;
  out << YAML::Key << "attention_dropout" << YAML::Value << decoder.attention_dropout;
  out << YAML::Key << "attention" << YAML::Value << decoder.attention << YAML::EndMap;
  out << YAML::Key << "encoder" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "width" << YAML::Value << encoder.width << YAML::Key << "heads" << YAML::Value << encoder.heads;
  out << YAML::Key << "num_latents" << YAML::Value << encoder.num_latents;
  out << YAML::Key << "encoder_layers" << YAML::Value << encoder.encoder_layers;
  out << YAML::Key << "decoder_layers" << YAML::Value << encoder.decoder_layers;
  out << YAML::Key << "embed_dim" << YAML::Value << encoder.embed_dim << YAML::Key << "num_freqs" << YAML::Value << encoder.num_freqs;
  out << YAML::Key << "include_pi" << YAML::Value << encoder.include_pi << YAML::Key << "qkv_bias" << YAML::Value << encoder.qkv_bias;
  out << YAML::Key << "point_queries" << YAML::Value << encoder.point_queries;
  out << YAML::Key << "trainable" << YAML::Value << encoder.trainable;
  out << YAML::Key << "occupancy_decoder" << YAML::Value << encoder.occupancy_decoder;
  out << YAML::Key << "init" << YAML::Value << encoder.init << YAML::EndMap;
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
  MESHLM_CHECK(static_cast<double>(max_faces) * 9 * max_seq_ratio + cond_length() + 4 < (1 << 30),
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
  return c;
}

}  // namespace meshlm
