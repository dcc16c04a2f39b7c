#pragma once
// Which of the neural kernels' instruction-set variants ("kernel sets") this CPU runs, and which
// one a process uses. No LibTorch: the binary checks INTERPLAY_KERNELS before any command runs.
// All kernel sets compute the same bits (predictor/src/kernels_generic.hpp); they differ in speed.

#include <string>
#include <vector>

namespace interplay::predictor {

enum class KernelSet { kScalar, kAvx2, kAvx512 };

/// "scalar", "avx2", "avx512".
const char* kernel_set_name(KernelSet s);
/// Whether this CPU runs the set (avx512: AVX-512 F, VL, DQ and BW; avx2: AVX2 and FMA; scalar: any x86-64).
bool kernel_set_supported(KernelSet s);
/// Every set this CPU runs, fastest first.
std::vector<KernelSet> supported_kernel_sets();
/// A set by name; throws std::invalid_argument naming the accepted names, or the sets this CPU runs.
KernelSet parse_kernel_set(const std::string& name, const std::string& what = "INTERPLAY_KERNELS");
/// The set a process uses unless a test forces another: INTERPLAY_KERNELS when set (auto, avx512,
/// avx2, scalar), else the fastest this CPU runs. Throws std::invalid_argument for a bad value.
KernelSet default_kernel_set();
/// The CPU's model name (/proc/cpuinfo), for benchmark reports.
std::string cpu_model();

}  // namespace interplay::predictor
