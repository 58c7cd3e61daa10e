// The goodness of fit of a calibration (SPEC §5.4 `goodness_of_fit`): is
// twice the final cost what a model that fits the data with the sensors'
// noise sigmas gives?
//
// At the minimum of a least-squares problem with m whitened residuals and n
// parameters (linear, or linearisable over the noise), 2 × cost ~ χ²(m - n)
// when the model holds and the sigmas are right, so
//
//   normalised = 2 cost / dof,   dof = residuals - parameters,
//
// is ≈ 1, and outside the two-sided χ²(dof) interval at false-alarm
// probability kFitFalseAlarm (1e-3: one clean calibration in a thousand
// warns) says that the residuals are not the stated noise: sigmas too small
// (or too large), outliers, or a model that does not fit (a trajectory
// interval far longer than the targets' manoeuvres, the ABCM far from its
// linearisation). Then the std, computed from those sigmas and that model,
// are not to be trusted.
//
// For huge dof that interval shrinks as 3.3 sqrt(2/dof) (±0.5 % at 10^6
// plots), below what model approximations that do not matter legitimately
// cost (the ABCM's second-order error, a trajectory model that is not the
// motion's exact one, sigmas known to a few per cent): a fit is also
// accepted within kFitRelativeSlack (10 %) of 1. Justification: a
// normalised cost of 1.1 means residuals sqrt(1.1) = 1.049 times the stated
// noise, i.e. std about 5 % too small, which is inside the 95 % NEES
// interval of any Monte Carlo shorter than ~700 runs (1 ± 1.96 sqrt(2/n))
// and finer than noise sigmas are usually known; a factor that moves a
// reported std by more than 5 % is reported.
//
// How the counts are made (the callers, batch/calibrate.cc): residuals are
// every whitened residual of the cost (3 per plot used, 3 per reference
// report, the trajectory formulation's motion-prior residuals w_k/σ, one
// per free bias or clock offset with a prior std); parameters are the
// free parameters the data and prior determine (free minus the posterior's
// null dimension: a direction nothing determines moves no residual) plus
// the eliminated ones (ML: 3 per multi-radar group, the target position;
// trajectory: per target nf (N + 2) spline coefficients on its nf axes
// with motion noise, 2 (position and velocity) per axis held straight;
// pairwise: none, its 3 (k - 1) residuals per group of k plots are already
// the target-free differences, the same count as ML's 3k - 3). In the
// trajectory formulation each w_k has one prior residual and one
// parameter, so they cancel: a target's share is 3 (plots + reports) - 6.
// The clock-offset gauge (trajectory_problem.h) is a hold, not a
// residual: not counted (the common offset it holds is either undetermined
// — in the null dimension — or held at the mean of the prior means, where
// its prior residual is 0 and adds nothing either).
// With a robust loss the cost is not a sum of squares: no check.
#ifndef RADREG_ANALYSIS_GOODNESS_OF_FIT_H_
#define RADREG_ANALYSIS_GOODNESS_OF_FIT_H_

#include <optional>
#include <string>

namespace radreg {

inline constexpr double kFitFalseAlarm = 1e-3;      // two-sided
inline constexpr double kFitRelativeSlack = 0.1;    // |normalised - 1| accepted whatever dof

struct GoodnessOfFit {
  bool checked = false;  // false: no solve, a robust loss, or dof <= 0
  std::string not_checked_because;
  double cost = 0.0;     // Ceres' cost, ½ Σ r²
  long residuals = 0;    // m
  long parameters = 0;   // n, eliminated ones included
  long eliminated = 0;   // of which target parameters
  long dof = 0;          // m - n
  double normalised = 0.0;             // 2 cost / dof
  double lower = 0.0, upper = 0.0;     // χ²(dof) interval / dof at kFitFalseAlarm
  bool fits = true;                    // inside [lower, upper] or within the slack
};

// checkable = false (a robust loss, an unsolved problem): `reason` says why.
GoodnessOfFit AssessFit(double cost, long residuals, long parameters, long eliminated, bool checkable,
                        const std::string& reason = "");

// The warning of a fit that does not fit (in words), or nothing.
std::optional<std::string> FitWarning(const GoodnessOfFit& fit);

}  // namespace radreg

#endif  // RADREG_ANALYSIS_GOODNESS_OF_FIT_H_
