#pragma once
// Writing an output file so that it is either complete or absent: the bytes go to a temporary
// file in the same folder, are flushed to disk, and the temporary is renamed over the target
// (rename is atomic on POSIX). A kill at any moment leaves the previous file or the new one,
// never a truncated one, and a failed write is an error, never reported as written.

#include <filesystem>
#include <string_view>

namespace interplay::sim {

/// Writes `bytes` to `file` atomically; throws std::runtime_error("file: cannot write: reason").
void write_file_atomic(const std::filesystem::path& file, std::string_view bytes);

}  // namespace interplay::sim
