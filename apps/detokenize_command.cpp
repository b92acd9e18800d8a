// meshlm detokenize: tokens.jsonl -> one OBJ per line, de-quantized to [-0.5, 0.5].
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <set>

#include "apps/commands.hpp"
#include "apps/tokenizer_flags.hpp"
#include "core/error.hpp"
#include "data/io/mesh_io.hpp"
#include "data/io/token_jsonl.hpp"
#include "data/mesh/quantize.hpp"
#include "data/tokenizers/tokenizer.hpp"

namespace meshlm::cli {
namespace {

struct Options {
  std::string method = "amt";
  TokenizerOptions tokenizer;
  std::string out_dir;
  std::string input;
  bool strict = false;
};

int run(const Options& opt) {
  namespace fs = std::filesystem;
  const auto tokenizer = make_tokenizer(opt.method, opt.tokenizer);
  std::error_code ec;
  fs::create_directories(opt.out_dir, ec);
  MESHLM_CHECK(!ec && fs::is_directory(opt.out_dir), opt.out_dir << ": cannot create output folder: " << ec.message());

  int written = 0, failed = 0;
  std::set<std::string> used_names;
  read_token_jsonl(opt.input, [&](std::size_t line, const TokenRecord& record) {
    if (!record.method.empty() && record.method != opt.method) return;  // other methods of a --method all file
    try {
      const QuantizedMesh mesh = tokenizer->decode(record.tokens);
      std::string stem = fs::path(record.name).stem().string();
      if (stem.empty()) stem = "line" + std::to_string(line);
      std::string name = stem + ".obj";
      if (!used_names.insert(name).second) {
        name = stem + "_line" + std::to_string(line) + ".obj";
        used_names.insert(name);
      }
      write_obj((fs::path(opt.out_dir) / name).string(), dequantize(mesh));
      ++written;
    } catch (const DecodeError& e) {
      ++failed;
      std::cerr << opt.input << ":" << line << " (" << record.name << "): does not decode as " << opt.method << ": "
                << e.what() << "\n";
    }
  });
  std::printf("decoded %d meshes into %s, %d failed\n", written, opt.out_dir.c_str(), failed);
  if (written == 0) return 1;
  return opt.strict && failed > 0 ? 1 : 0;
}

}  // namespace

std::function<int()> add_detokenize_command(CLI::App& app) {
  auto opt = std::make_shared<Options>();
  CLI::App* sub = app.add_subcommand("detokenize", "Decode tokens.jsonl lines into OBJ meshes");
  sub->add_option("--method", opt->method, joined_tokenizer_names(" | "))->capture_default_str();
  add_tokenizer_flags(sub, &opt->tokenizer);
  sub->add_option("--out", opt->out_dir, "output folder")->required();
  sub->add_flag("--strict", opt->strict, "exit 1 if any line fails to decode");
  sub->add_option("tokens", opt->input, "tokens.jsonl")->required();
  return [opt] { return run(*opt); };
}

}  // namespace meshlm::cli
