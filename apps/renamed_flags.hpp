// Flag names with one meaning across the subcommands: `--out` is where a
// command writes, `--data` a prepared .h5 it reads, `--num-points` a count of
// encoder points (generate's `--points` is its .npy clouds). The spellings
// they replaced keep working for one release, as second names of the same
// options; using one prints a line on stderr.
#pragma once

#include <cstdio>
#include <cstring>
#include <string>

namespace meshlm::cli {

struct RenamedFlag {
  const char* command;  // the subcommand it was renamed in
  const char* old_name;
  const char* name;
};

inline constexpr RenamedFlag kRenamedFlags[] = {
    {"tokenize", "--output", "--out"},       {"prepare", "--output", "--out"},
    {"merge-datasets", "--output", "--out"}, {"select-records", "--output", "--out"},
    {"select-records", "--input", "--data"}, {"eval", "--points", "--num-points"},
    {"eval-occupancy", "--points", "--num-points"}, {"self-sample", "--points", "--num-points"},
};

// The CLI11 name list of `name` in `command`: "--out,--output" where it
// was renamed, else `name`.
inline std::string flag_names(const std::string& command, const std::string& name) {
  for (const RenamedFlag& r : kRenamedFlags)
    if (command == r.command && name == r.name) return name + "," + r.old_name;
  return name;
}

// One stderr line per old spelling on the command line (argv[1] is the
// subcommand).
inline void warn_renamed_flags(int argc, char** argv) {
  if (argc < 2) return;
  for (int i = 2; i < argc; ++i)
    for (const RenamedFlag& r : kRenamedFlags) {
      const std::size_t n = std::strlen(r.old_name);
      if (std::strcmp(argv[1], r.command) == 0 && std::strncmp(argv[i], r.old_name, n) == 0 &&
          (argv[i][n] == '\0' || argv[i][n] == '='))
        std::fprintf(stderr, "meshlm %s: %s is deprecated and goes in the next release; use %s\n", r.command, r.old_name,
                     r.name);
    }
}

}  // namespace meshlm::cli
