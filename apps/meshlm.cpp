// meshlm: the command-line entry point. Errors from any layer are caught here
// once, printed, and turned into a non-zero exit status.
#include <iostream>
#include <map>

#include "apps/commands.hpp"
#include "data/error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"meshlm: autoregressive artist-mesh generation (MeshAnything V2 reproduction)"};
  app.require_subcommand(1);
  std::map<CLI::App*, std::function<int()>> actions;
  auto add = [&](const std::function<std::function<int()>(CLI::App&)>& adder) {
    const std::size_t before = app.get_subcommands({}).size();
    auto action = adder(app);
    actions[app.get_subcommands({})[before]] = action;
  };
  add(meshlm::cli::add_tokenize_command);
  add(meshlm::cli::add_detokenize_command);
  add(meshlm::cli::add_generate_command);
  add(meshlm::cli::add_init_model_command);
  add(meshlm::cli::add_prepare_command);
  add(meshlm::cli::add_merge_datasets_command);
  add(meshlm::cli::add_train_command);
  add(meshlm::cli::add_eval_command);
  add(meshlm::cli::add_sweep_command);
  add(meshlm::cli::add_launch_command);
  add(meshlm::cli::add_compare_command);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    for (auto& [sub, action] : actions)
      if (sub->parsed()) return action();
  } catch (const meshlm::Error& e) {
    std::cerr << "meshlm: error: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "meshlm: unexpected error: " << e.what() << "\n";
    return 1;
  }
  return 1;
}
