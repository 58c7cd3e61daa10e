#include "analysis/goodness_of_fit.h"

#include <cmath>
#include <cstdio>

#include <boost/math/distributions/chi_squared.hpp>

namespace radreg {

GoodnessOfFit AssessFit(double cost, long residuals, long parameters, long eliminated, bool checkable,
                        const std::string& reason) {
  GoodnessOfFit f;
  f.cost = cost;
  f.residuals = residuals;
  f.parameters = parameters;
  f.eliminated = eliminated;
  f.dof = residuals - parameters;
  if (f.dof > 0) f.normalised = 2.0 * cost / static_cast<double>(f.dof);
  if (!checkable) {
    f.not_checked_because = reason;
    return f;
  }
  if (f.dof <= 0) {
    f.not_checked_because = "no degrees of freedom (as many parameters as residuals)";
    return f;
  }
  const boost::math::chi_squared chi2(static_cast<double>(f.dof));
  f.lower = boost::math::quantile(chi2, kFitFalseAlarm / 2) / f.dof;
  f.upper = boost::math::quantile(boost::math::complement(chi2, kFitFalseAlarm / 2)) / f.dof;
  f.checked = true;
  const bool outside = !(f.normalised >= f.lower && f.normalised <= f.upper);
  f.fits = !outside || std::abs(f.normalised - 1.0) <= kFitRelativeSlack;
  return f;
}

std::optional<std::string> FitWarning(const GoodnessOfFit& f) {
  if (!f.checked || f.fits) return std::nullopt;
  char buf[700];
  if (f.normalised > 1.0) {
    std::snprintf(buf, sizeof buf,
                  "the model does not fit the data: twice the cost over its %ld degrees of freedom is %.3g, "
                  "outside [%.3g, %.3g] where a fit with the stated noise lies (chi-square, false alarm %.0e): "
                  "the residuals are %.3g times the noise sigmas of the sensors file (sigmas too small, "
                  "outliers, or a model that does not fit: a trajectory interval too long for the targets' "
                  "manoeuvres, the ABCM far from its linearisation); the estimates may be biased and the std "
                  "are not to be trusted (too small)",
                  f.dof, f.normalised, f.lower, f.upper, kFitFalseAlarm, std::sqrt(f.normalised));
  } else {
    std::snprintf(buf, sizeof buf,
                  "the residuals are smaller than the stated noise: twice the cost over its %ld degrees of "
                  "freedom is %.3g, outside [%.3g, %.3g] where a fit with the stated noise lies (chi-square, "
                  "false alarm %.0e): the noise sigmas of the sensors file look %.3g times too large; the std "
                  "are not to be trusted (too large)",
                  f.dof, f.normalised, f.lower, f.upper, kFitFalseAlarm, 1.0 / std::sqrt(f.normalised));
  }
  return std::string(buf);
}

}  // namespace radreg
