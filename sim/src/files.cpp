#include "interplay/sim/files.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>

namespace interplay::sim {

std::string read_file(const std::filesystem::path& file) {
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec)) throw std::runtime_error(file.string() + ": is a folder: expected a file");
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open (no such file or no permission)");
  std::string bytes;
  try {
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  } catch (const std::exception&) {
    throw std::runtime_error(file.string() + ": read error");
  }
  if (in.bad()) throw std::runtime_error(file.string() + ": read error");
  return bytes;
}

void make_folder(const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the folder: " + ec.message());
}

void write_file_atomic(const std::filesystem::path& file, std::string_view bytes) {
  const auto fail = [&](const std::string& what, int err) {
    throw std::runtime_error(file.string() + ": cannot write: " + what + " (" + std::strerror(err) + ")");
  };
  // One temporary per process: two writers of the same file do not share a temporary.
  const std::filesystem::path tmp = file.string() + ".tmp" + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot create " + tmp.filename().string(), errno);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : EIO;
      ::close(fd);
      ::unlink(tmp.c_str());
      fail("write failed", err);
    }
    done += static_cast<std::size_t>(n);
  }
  const int synced = ::fsync(fd), sync_err = errno;
  if (::close(fd) != 0 || synced != 0) {
    const int err = synced != 0 ? sync_err : errno;
    ::unlink(tmp.c_str());
    fail("flush failed", err);
  }
  if (::rename(tmp.c_str(), file.c_str()) != 0) {
    const int err = errno;
    ::unlink(tmp.c_str());
    fail("rename failed", err);
  }
}

}  // namespace interplay::sim
