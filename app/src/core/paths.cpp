#include "core/paths.hpp"

#include <unistd.h>

#include <cstdlib>
#include <system_error>
#include <vector>

namespace interplay::app {

namespace fs = std::filesystem;

namespace {

fs::path executable_dir() {
  std::error_code ec;
  const fs::path self = fs::read_symlink("/proc/self/exe", ec);
  return ec ? fs::path() : self.parent_path();
}

std::vector<fs::path> data_roots() {
  std::vector<fs::path> roots;
  if (const char* env = std::getenv("INTERPLAY_DATA"); env && *env) roots.emplace_back(env);
  if (const fs::path bin = executable_dir(); !bin.empty()) roots.push_back(bin.parent_path() / "share" / "interplay");
  return roots;
}

}  // namespace

fs::path data_file(const std::string& relative) {
  std::error_code ec;
  if (fs::exists(relative, ec)) return relative;
  for (const fs::path& root : data_roots())
    if (fs::exists(root / relative, ec)) return root / relative;
  return relative;
}

std::string data_folder_description() {
  std::string out;
  std::error_code ec;
  for (const fs::path& root : data_roots())
    out += (out.empty() ? "" : ", ") + root.string() + (fs::exists(root / "models", ec) ? "" : " (absent)");
  return out;
}

}  // namespace interplay::app
