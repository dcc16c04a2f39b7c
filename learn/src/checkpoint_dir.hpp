#pragma once
// A checkpoint is a folder of several files (model, optimiser, state) that must agree with each
// other. It is written whole into `checkpoint.new/`, then swapped in by renames; a kill at any
// moment leaves `checkpoint/` or `checkpoint.old/` complete, and resuming takes the complete one.
//
//   write: checkpoint.new/ (filled, state.json last)  ->  checkpoint/ -> checkpoint.old/,
//          checkpoint.new/ -> checkpoint/, checkpoint.old/ removed
//   read:  checkpoint/ if it holds state.json, else checkpoint.old/ (a kill between the renames)

#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>

namespace interplay::learn {

/// An empty `run_dir/checkpoint.new/` to fill (a leftover from a killed write is discarded).
inline std::filesystem::path begin_checkpoint(const std::filesystem::path& run_dir) {
  const std::filesystem::path next = run_dir / "checkpoint.new";
  std::error_code ec;
  std::filesystem::remove_all(next, ec);
  std::filesystem::create_directories(next, ec);
  if (ec) throw std::runtime_error(next.string() + ": cannot create the checkpoint folder: " + ec.message());
  return next;
}

/// Makes the filled `checkpoint.new/` the run's checkpoint.
inline void commit_checkpoint(const std::filesystem::path& run_dir) {
  namespace fs = std::filesystem;
  const fs::path cur = run_dir / "checkpoint", old = run_dir / "checkpoint.old", next = run_dir / "checkpoint.new";
  std::error_code ec;
  fs::remove_all(old, ec);
  if (fs::exists(cur)) fs::rename(cur, old, ec);
  if (ec) throw std::runtime_error(cur.string() + ": cannot move the previous checkpoint aside: " + ec.message());
  fs::rename(next, cur, ec);
  if (ec) throw std::runtime_error(next.string() + ": cannot commit the checkpoint: " + ec.message());
  fs::remove_all(old, ec);  // best effort: a leftover is ignored when `checkpoint/` is complete
}

/// The folder of the last complete checkpoint, or an empty path when there is none.
inline std::filesystem::path complete_checkpoint(const std::filesystem::path& run_dir) {
  for (const char* name : {"checkpoint", "checkpoint.old"})
    if (std::filesystem::exists(run_dir / name / "state.json")) return run_dir / name;
  return {};
}

}  // namespace interplay::learn
