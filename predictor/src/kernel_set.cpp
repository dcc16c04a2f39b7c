#include "interplay/predictor/kernel_set.hpp"

#include <cstdlib>
#include <fstream>
#include <stdexcept>

namespace interplay::predictor {

namespace {
constexpr KernelSet kAll[] = {KernelSet::kAvx512, KernelSet::kAvx2, KernelSet::kScalar};
}

const char* kernel_set_name(KernelSet s) {
  switch (s) {
    case KernelSet::kAvx512: return "avx512";
    case KernelSet::kAvx2: return "avx2";
    case KernelSet::kScalar: return "scalar";
  }
  return "?";
}

bool kernel_set_supported(KernelSet s) {
  switch (s) {
    case KernelSet::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512dq") &&
             __builtin_cpu_supports("avx512bw");
    case KernelSet::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case KernelSet::kScalar: return true;
  }
  return false;
}

std::vector<KernelSet> supported_kernel_sets() {
  std::vector<KernelSet> out;
  for (KernelSet s : kAll)
    if (kernel_set_supported(s)) out.push_back(s);
  return out;
}

KernelSet parse_kernel_set(const std::string& name, const std::string& what) {
  for (KernelSet s : kAll) {
    if (name != kernel_set_name(s)) continue;
    if (!kernel_set_supported(s)) {
      std::string runs;
      for (KernelSet t : supported_kernel_sets()) runs += (runs.empty() ? "" : ", ") + std::string(kernel_set_name(t));
      throw std::invalid_argument(what + "=" + name + ": this CPU does not support " + name + " (it runs: " + runs + ")");
    }
    return s;
  }
  throw std::invalid_argument(what + "=" + name + ": unknown kernel set (expected auto, avx512, avx2 or scalar)");
}

KernelSet default_kernel_set() {
  const char* v = std::getenv("INTERPLAY_KERNELS");
  if (v && *v && std::string(v) != "auto") return parse_kernel_set(v);
  return supported_kernel_sets().front();
}

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return line.substr(line.find_first_not_of(" \t", colon + 1));
    }
  return "unknown CPU";
}

}  // namespace interplay::predictor
