#pragma once
// Files in and out. Reading: a folder or an unreadable path is one error naming it (not a stream
// exception from deep inside the standard library). Writing: an output file is complete or absent: the bytes go to a temporary
// file in the same folder, are flushed to disk, and the temporary is renamed over the target
// (rename is atomic on POSIX). A kill at any moment leaves the previous file or the new one,
// never a truncated one, and a failed write is an error, never reported as written.

#include <filesystem>
#include <string>
#include <string_view>

namespace interplay::sim {

/// The bytes of `file`; throws std::runtime_error("file: is a folder: expected a file" / "cannot
/// open ..." / "read error ...").
std::string read_file(const std::filesystem::path& file);

/// Creates a folder and its parents; throws std::runtime_error("dir: cannot create the folder: reason").
void make_folder(const std::filesystem::path& dir);

/// Writes `bytes` to `file` atomically; throws std::runtime_error("file: cannot write: reason").
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

}  // namespace interplay::sim
