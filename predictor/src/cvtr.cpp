#include "interplay/predictor/cvtr.hpp"

#include <cmath>

namespace interplay::predictor {

void cvtr_rollout(double x, double y, double heading, double speed, double yaw_rate, float* out) {
  const double dt = sim::Trajectory::kDt;
  for (int t = 0; t < sim::Prediction::kSteps; ++t) {
    // Exact integration of a constant turn (an arc), or a straight line when the rate is ~0.
    if (std::abs(yaw_rate) > 1e-6) {
      const double h1 = heading + yaw_rate * dt;
      x += speed / yaw_rate * (std::sin(h1) - std::sin(heading));
      y -= speed / yaw_rate * (std::cos(h1) - std::cos(heading));
      heading = h1;
    } else {
      x += speed * std::cos(heading) * dt;
      y += speed * std::sin(heading) * dt;
    }
    out[3 * t + 0] = static_cast<float>(x);
    out[3 * t + 1] = static_cast<float>(y);
    out[3 * t + 2] = static_cast<float>(heading);
  }
}

sim::Prediction CvtrPredictor::predict(const sim::Observation& obs, const sim::PlanBatch& plans) {
  sim::Prediction p;
  p.candidates = plans.count;
  p.shared = true;  // the plan does not matter to CVTR: one block serves every candidate
  p.data.assign(static_cast<std::size_t>(sim::Prediction::kAgents) * sim::Prediction::kSteps * sim::Prediction::kDim, 0.0f);
  constexpr int H = sim::Observation::kHistory, D = sim::Observation::kStateDim;
  for (int i = 0; i < sim::Prediction::kAgents; ++i) {
    const float* hist = obs.neighbors_state.data() + static_cast<std::size_t>(i) * H * D;
    const float* now = hist + (H - 1) * D;
    p.valid[static_cast<std::size_t>(i)] = now[0] != 0.0f;  // the reference's presence test
    if (!p.valid[static_cast<std::size_t>(i)]) continue;
    const float* prev = hist + (H - 2) * D;
    const bool has_prev = prev[0] != 0.0f;
    const double speed = std::hypot(now[3], now[4]);
    const double yaw_rate = has_prev ? std::remainder(static_cast<double>(now[2]) - prev[2], 2.0 * M_PI) / sim::Trajectory::kDt : 0.0;
    cvtr_rollout(now[0], now[1], now[2], speed, yaw_rate,
                 p.data.data() + static_cast<std::size_t>(i) * sim::Prediction::kSteps * sim::Prediction::kDim);
  }
  return p;
}

}  // namespace interplay::predictor
