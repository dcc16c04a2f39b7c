#pragma once
// Gradient steps on the interaction-aware predictor (LibTorch behind a pimpl).

#include <cstdint>
#include <filesystem>
#include <memory>

#include "interplay/learn/replay_buffer.hpp"
#include "interplay/predictor/neural.hpp"

namespace interplay::learn {

/// The paper's optimisation: Adam, lr 2e-4 decayed x0.8 every 5000 steps, gradient-norm clip 5,
/// smooth-L1 over valid targets.
struct OptimParams {
  double learning_rate = 2e-4;
  double decay = 0.8;
  int decay_every_steps = 5000;
  double grad_clip_norm = 5.0;

  template <class V>
  void visit(V& v) {
    v.field("learning_rate", learning_rate, 1e-7, 1.0, "", "Adam's initial learning rate");
    v.field("decay", decay, 0.01, 1.0, "", "learning-rate factor every decay_every_steps (StepLR)");
    v.field("decay_every_steps", decay_every_steps, 1, 100000000, "steps", "gradient steps between decays");
    v.field("grad_clip_norm", grad_clip_norm, 0.01, 1000.0, "", "gradients are scaled to at most this 2-norm");
  }
};

/// Where one gradient step's time went (ms); filled when asked for (perf train).
struct StepTiming {
  double encoder_forward = 0.0;   ///< scene encoder (agents, map, attention, gate)
  double decoder_forward = 0.0;   ///< the fused 30-step GRU decoder
  double loss = 0.0;              ///< masked smooth-L1 and the ADE/FDE figures
  double decoder_backward = 0.0;  ///< from the loss to the decoder's input gradients
  double encoder_backward = 0.0;  ///< the rest of the backward pass
  double optimizer = 0.0;         ///< gradient-norm clip and Adam over the flat parameter buffer
  double total() const { return encoder_forward + decoder_forward + loss + decoder_backward + encoder_backward + optimizer; }
};

struct StepStats {
  long step = 0;       ///< gradient steps taken so far
  double loss = 0.0;   ///< smooth-L1 over valid targets
  double ade = 0.0;    ///< m: mean position error over valid future steps
  double fde = 0.0;    ///< m: position error at the last step, where valid
  double learning_rate = 0.0;
};

/// Adam (PyTorch's formula, β = 0.9 / 0.999, ε = 1e-8) over one flat buffer that holds every
/// parameter of the model (the model's tensors become views into it), with the gradient-norm clip
/// on one flat gradient buffer. Gradient steps run on `threads` torch threads; the caller's thread
/// setting (e.g. 1 for planning) is restored after each step.
class Trainer {
 public:
  Trainer(predictor::NeuralPredictor& model, OptimParams params, int threads = 1);
  ~Trainer();
  /// One step: forward in training mode, loss, backward, clip, Adam, schedule.
  StepStats step(const TrainingBatch& batch, StepTiming* timing = nullptr);
  /// Loss and errors without updating (evaluation mode).
  StepStats evaluate(const TrainingBatch& batch);
  long steps() const;
  int threads() const;
  /// The optimizer's moments, the step count and the torch random stream (dropout), written
  /// atomically; load_state() throws std::runtime_error naming the file when it is corrupt or from
  /// another version.
  void save_state(const std::filesystem::path& file) const;
  void load_state(const std::filesystem::path& file);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace interplay::learn
