// The work of the measurement model that depends only on the biases, done
// once per evaluation point instead of once per plot: T_p2ENU and its three
// attitude-bias derivatives of each radar on a stabilised platform
// (residuals/attitude_rotation.h). Ceres calls PrepareForEvaluation before
// every evaluation of the problem, with the parameter blocks (the bias
// storage this cache reads) already set to the point to evaluate
// (ceres::EvaluationCallback); BatchProblem also calls Update() after a
// solve. The analytic functors hold a pointer to their radar's rotation and
// use it only when it is current for the biases they are given (a plot on
// an unstabilised platform computes its own from the reported attitude).
#ifndef RADREG_BATCH_REDUCED_ATTITUDE_CACHE_H_
#define RADREG_BATCH_REDUCED_ATTITUDE_CACHE_H_

#include <vector>

#include <ceres/evaluation_callback.h>

#include "model/bias.h"
#include "residuals/attitude_rotation.h"

namespace radreg {

class AttitudeCache final : public ceres::EvaluationCallback {
 public:
  // `biases` (one block per radar) must outlive the cache and keep its size.
  explicit AttitudeCache(const std::vector<BiasVector>* biases)
      : biases_(biases), rotations_(biases->size()) {
    Update();
  }

  void PrepareForEvaluation(bool /*evaluate_jacobians*/, bool new_evaluation_point) override {
    if (new_evaluation_point) Update();
  }

  void Update() {
    for (size_t r = 0; r < rotations_.size(); ++r)
      rotations_[r] = AttitudeRotationAt((*biases_)[r].data(), ReportedAttitude{});
  }

  // Radar r's rotation; the pointer stays valid for the cache's lifetime.
  const AttitudeRotation* rotation(int r) const { return &rotations_[r]; }

 private:
  const std::vector<BiasVector>* biases_;
  std::vector<AttitudeRotation> rotations_;
};

}  // namespace radreg

#endif  // RADREG_BATCH_REDUCED_ATTITUDE_CACHE_H_
