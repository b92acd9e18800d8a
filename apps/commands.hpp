// The meshlm subcommands: each registers its options on the CLI and runs.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace meshlm::cli {

// Each returns the action to run when its subcommand was chosen; the action
// returns the process exit status.
std::function<int()> add_tokenize_command(CLI::App& app);
std::function<int()> add_detokenize_command(CLI::App& app);
std::function<int()> add_generate_command(CLI::App& app);
std::function<int()> add_init_model_command(CLI::App& app);
std::function<int()> add_prepare_command(CLI::App& app);
std::function<int()> add_merge_datasets_command(CLI::App& app);
std::function<int()> add_select_records_command(CLI::App& app);
std::function<int()> add_train_command(CLI::App& app);
std::function<int()> add_eval_command(CLI::App& app);
std::function<int()> add_eval_occupancy_command(CLI::App& app);
std::function<int()> add_sweep_command(CLI::App& app);
std::function<int()> add_launch_command(CLI::App& app);
std::function<int()> add_compare_command(CLI::App& app);
std::function<int()> add_self_sample_command(CLI::App& app);
std::function<int()> add_corpus_manifest_command(CLI::App& app);
std::function<int()> add_formats_command(CLI::App& app);
std::function<int()> add_neighbours_command(CLI::App& app);

}  // namespace meshlm::cli
