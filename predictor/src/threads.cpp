#include "threads.hpp"

#include <omp.h>

#include <ATen/Parallel.h>

#include <algorithm>

namespace interplay::predictor {

// at::get_num_threads() first: it initialises the thread's count once (to LibTorch's default),
// which would otherwise overwrite a count set before it.
IntraOpThreads::IntraOpThreads(int n) : previous_(at::get_num_threads()) {
  if (std::max(1, n) != previous_) omp_set_num_threads(std::max(1, n));
}
IntraOpThreads::~IntraOpThreads() {
  if (omp_get_max_threads() != previous_) omp_set_num_threads(previous_);
}

}  // namespace interplay::predictor
