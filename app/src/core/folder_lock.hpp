#pragma once
// One writer per run folder. Two trainings of the same folder (an experiment started twice, a
// resume typed while the first still runs) would both write its checkpoint and logs; the second
// is refused at once instead. flock on FOLDER/.lock: the kernel drops it when the process ends,
// however it ends, so a killed run never leaves a stale lock.

#include <filesystem>
#include <string>

namespace interplay::app {

class FolderLock {
 public:
  /// Makes `dir` and takes its lock; throws std::runtime_error naming the folder, `what` holds
  /// it (e.g. "a training") and the holder's process id when another process has it.
  FolderLock(const std::filesystem::path& dir, const std::string& what);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

/// Whether a process holds `dir`'s lock now (a training or experiment is running in it).
bool folder_locked(const std::filesystem::path& dir);

}  // namespace interplay::app
