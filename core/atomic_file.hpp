// Writes that a crash, a kill or a full disk cannot leave half done: the new
// contents go to a temporary name beside the target, are fsynced, and are
// renamed over the target; the folder is fsynced so the rename itself
// survives a power cut. A reader sees the old file or the new one, never a
// mix, and a failed write leaves the old file as it was.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace meshlm {

// `contents` as the whole of `path`.
void write_file_atomically(const std::filesystem::path& path, std::string_view contents);

// The whole of `path` as `write` streams it (for large outputs).
void write_file_atomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

// Where a writer that opens files by name (HDF5, a checkpoint folder) puts
// what `move_into_place` later moves onto `path`.
std::filesystem::path temporary_path_for(const std::filesystem::path& path);

// Moves a finished file or folder onto `to`: fsync of `from`, rename (a file
// `to` is replaced; a folder `to` is removed first), fsync of the parent.
void move_into_place(const std::filesystem::path& from, const std::filesystem::path& to);

// " (N MB free in DIR)" for the folder holding `path` (or the folder `path`
// itself), so that a write that fails on a full disk says so; "" when unknown.
std::string free_space_note(const std::filesystem::path& path);

// fsync of a file or folder; errors are ignored (best effort on filesystems
// that refuse it for folders).
void fsync_path(const std::filesystem::path& path);

}  // namespace meshlm
