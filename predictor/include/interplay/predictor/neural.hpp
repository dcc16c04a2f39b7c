#pragma once
// The interaction-aware neural predictor (LibTorch behind a pimpl: no torch header here).

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "interplay/sim/prediction.hpp"

namespace interplay::predictor {

/// Max absolute error of one tensor against the reference.
struct TensorCheck {
  std::string name;
  double max_abs_error = 0.0;
  double tolerance = 0.0;
  bool ok() const { return max_abs_error <= tolerance; }
};

struct ParityReport {
  std::string case_dir;
  int batch = 0;
  std::vector<TensorCheck> tensors;
  bool ok() const {
    for (const TensorCheck& t : tensors)
      if (!t.ok()) return false;
    return !tensors.empty();
  }
};

/// Loads reference weights (weights.json + its .bin) and runs one reference case directory
/// (manifest.json + .bin tensors), comparing the prediction and every intermediate. Throws
/// std::runtime_error naming the file and the problem for missing, truncated or mismatched files.
ParityReport check_parity(const std::filesystem::path& weights_json, const std::filesystem::path& case_dir);

/// The implementation the float kernels of training and planning use on this CPU: "avx512", or
/// "portable" (plain loops and LibTorch's GEMM; also when INTERPLAY_KERNELS=portable is set).
std::string kernel_isa();

struct NeuralOptions {
  int threads = 1;  ///< torch intra-op threads, set explicitly
  std::string device = "cpu";
};

class PredictorNet;  // the LibTorch module (predictor/src/torch_model.hpp, private to the torch side)

class NeuralPredictor final : public sim::Predictor {
 public:
  /// From the reference export (weights.json); the variant (with or without interaction) is read
  /// from the tensors it holds.
  static std::unique_ptr<NeuralPredictor> from_reference(const std::filesystem::path& weights_json, NeuralOptions options = {});
  /// From interplay's own checkpoint (configuration + weights + checksum).
  static std::unique_ptr<NeuralPredictor> load(const std::filesystem::path& checkpoint, NeuralOptions options = {});
  /// A freshly initialised model (seeded), for training.
  static std::unique_ptr<NeuralPredictor> create(bool use_interaction, std::uint64_t seed, NeuralOptions options = {});
  ~NeuralPredictor() override;

  /// Encodes the scene once and decodes all candidates x agents in one batch.
  sim::Prediction predict(const sim::Observation& observation, const sim::PlanBatch& plans) override;
  std::string name() const override;
  bool use_interaction() const;
  /// Writes the checkpoint atomically (temporary file + rename).
  void save(const std::filesystem::path& checkpoint) const;

  struct Impl;

 private:
  // The torch side (training, benchmarks, the parity check) reaches the module through these.
  friend PredictorNet& net_of(NeuralPredictor& predictor);
  friend ParityReport check_parity(const std::filesystem::path& weights_json, const std::filesystem::path& case_dir);
  Impl& impl() { return *impl_; }
  explicit NeuralPredictor(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace interplay::predictor
