// meshlm-torch: every meshlm command, LibTorch linked. `meshlm` hands the
// model commands to it; sweeps and launch start their children through it.
#include "apps/run_app.hpp"

int main(int argc, char** argv) {
  CLI::App app{"meshlm: autoregressive artist-mesh generation (MeshAnything V2 reproduction)"};
  app.require_subcommand(1);
  std::vector<meshlm::cli::CommandAdder> adders = meshlm::cli::torch_free_commands();
  for (auto adder : {meshlm::cli::add_generate_command, meshlm::cli::add_init_model_command, meshlm::cli::add_train_command,
                     meshlm::cli::add_eval_command, meshlm::cli::add_eval_occupancy_command,
                     meshlm::cli::add_sweep_command, meshlm::cli::add_self_sample_command})
    adders.push_back(adder);
  return meshlm::cli::run_app(app, adders, argc, argv);
}
