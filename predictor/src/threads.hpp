#pragma once
// The intra-op thread count of the calling thread (what at::parallel_for splits work among),
// changed through OpenMP directly. torch::set_num_threads also rebuilds LibTorch's second thread
// pool (pthreadpool, used only by its mobile kernels) on every call; its workers then spin for a
// while and take a core from the computation (a training step toggles 1 <-> 2 threads around every
// gradient step: 12 % of the samples of a 2-core run were that pool spinning).

namespace interplay::predictor {

/// Sets and restores the calling thread's intra-op thread count.
class IntraOpThreads {
 public:
  explicit IntraOpThreads(int n);
  ~IntraOpThreads();
  IntraOpThreads(const IntraOpThreads&) = delete;
  IntraOpThreads& operator=(const IntraOpThreads&) = delete;

 private:
  int previous_;
};

}  // namespace interplay::predictor
