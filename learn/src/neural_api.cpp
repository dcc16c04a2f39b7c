// The exported table of libinterplay_neural.so (see neural_api.hpp).

#include "interplay/learn/neural_api.hpp"

#include "kernels.hpp"

namespace interplay::learn {

namespace {

std::unique_ptr<sim::Predictor> load_predictor(const std::string& file, const std::string& device) {
  predictor::NeuralOptions o;
  o.device = device;
  if (file.size() > 5 && file.substr(file.size() - 5) == ".json") return predictor::NeuralPredictor::from_reference(file, o);
  return predictor::NeuralPredictor::load(file, o);
}

void with_kernels(const std::string& set, const std::function<void()>& f) {
  const predictor::kernels::IsaScope scope(predictor::parse_kernel_set(set, "--kernels"));
  f();
}

const NeuralApi kApi{&load_predictor,      &predictor::check_parity, &predictor::benchmark_predictor, &benchmark_training,
                     &run_training,        &resume_training,         &predictor::kernel_isa,
                     &run_rl_training,     &resume_rl_training,      &load_policy,
                     &benchmark_rl,        &with_kernels};

}  // namespace

}  // namespace interplay::learn

extern "C" const interplay::learn::NeuralApi* interplay_neural_api() { return &interplay::learn::kApi; }
