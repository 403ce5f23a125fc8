#pragma once
// Small files (settings, tokens) written so that a crash, a full disk or a failing device leaves
// the old contents or the new, never a torn file: a temporary beside the file, fsync, rename,
// fsync of the folder. The temporary is named ".<file>-<pid>-<random>", so a sweep can tell the
// leftovers of processes that died mid-write from those of live ones.

#include <filesystem>
#include <string>
#include <vector>

namespace semvtr {

// `mode` applies (before the umask) from the temporary's creation on: 0600 keeps a secret
// unreadable by others even for an instant. Throws StoreError(io) naming the path and the
// operating system's reason; the old file is then untouched.
void write_file_durably(const std::filesystem::path& path, const std::string& bytes, unsigned mode = 0644);

// Deletes the temporaries directly in `dir` that write_file_durably (or the route store) left
// when their process died; returns them. A folder that cannot be listed throws StoreError(io).
std::vector<std::filesystem::path> remove_abandoned_temporaries(const std::filesystem::path& dir);

}  // namespace semvtr
