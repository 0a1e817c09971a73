#pragma once
// Files that matter are written to a temporary name in the same folder and renamed into place,
// so an interrupted program never leaves a truncated file where a good one was.
#include <functional>
#include <string>

namespace skelmo {

void write_file_atomic(const std::string& path, const std::string& content);

// `write` fills the temporary path; on success it is renamed to `path`, on failure removed.
void write_atomic_with(const std::string& path,
                       const std::function<void(const std::string&)>& write);

// Removes the temporaries ("NAME.tmp<pid>...") that processes no longer running left in `dir`
// (a killed run); those of a live process stay. Nothing happens for a missing folder.
void remove_stale_temporaries(const std::string& dir);

// Creates the folder (and parents) or throws InputError naming it.
void create_directories_or_throw(const std::string& dir, const std::string& what);

}  // namespace skelmo
