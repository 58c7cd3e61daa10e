// HessianJet: Ceres' nested Jet, ceres::Jet<ceres::Jet<double, 3>, 3>,
// usable as the scalar of the model's templates (model/measurement.h),
// to take second derivatives in 3 variables by automatic differentiation.
//
// The nested Jet alone does not fit the templates: they write constants
// as T(1.0) and mix T with double (x / σ, 2.0 * x), and a Jet<Jet<double>>
// has neither a constructor from double nor operators with double (its
// scalar is a Jet). This wrapper adds exactly those, forwarding every
// operation to Ceres' own (no derivative rule is written here), and the
// ScalarPart / ScalarValue the templates branch on. (Not for WrapPi,
// model/angles.h, which reads a Jet's member a: differentiate the
// prediction, whose derivatives the wrapped residual shares.)
//
//   Seed(x, i): the variable i (0..2) at x.   Value, Gradient, Hessian: read back.
#ifndef RADREG_RESIDUALS_HESSIAN_JET_H_
#define RADREG_RESIDUALS_HESSIAN_JET_H_

#include <cmath>
#include <limits>

#include <ceres/jet.h>
#include <Eigen/Core>

namespace radreg {

struct HessianJet {
  using Inner = ceres::Jet<double, 3>;
  using Nested = ceres::Jet<Inner, 3>;
  Nested j;

  HessianJet() = default;
  HessianJet(double x) : j(Inner(x)) {}  // NOLINT: constants, as T(1.0) and x / 2.0 need
  explicit HessianJet(const Nested& n) : j(n) {}

  static HessianJet Seed(double x, int i) {
    HessianJet h;
    h.j.a = Inner(x, i);
    h.j.v[i] = Inner(1.0);
    return h;
  }
  double Value() const { return j.a.a; }
  double Gradient(int i) const { return j.a.v[i]; }
  // ∂²/∂x_i∂x_j (the outer derivative's inner one).
  double Hessian(int i, int k) const { return j.v[i].v[k]; }

  HessianJet& operator+=(const HessianJet& y) { return *this = HessianJet(j + y.j); }
  HessianJet& operator-=(const HessianJet& y) { return *this = HessianJet(j - y.j); }
  HessianJet& operator*=(const HessianJet& y) { return *this = HessianJet(j * y.j); }
  HessianJet& operator/=(const HessianJet& y) { return *this = HessianJet(j / y.j); }
};

inline HessianJet operator-(const HessianJet& x) { return HessianJet(-x.j); }
inline HessianJet operator+(const HessianJet& x) { return x; }
#define RADREG_HESSIAN_JET_BINARY(op)                                                                    \
  inline HessianJet operator op(const HessianJet& x, const HessianJet& y) { return HessianJet(x.j op y.j); } \
  inline HessianJet operator op(const HessianJet& x, double s) { return HessianJet(x.j op HessianJet::Inner(s)); } \
  inline HessianJet operator op(double s, const HessianJet& y) { return HessianJet(HessianJet::Inner(s) op y.j); }
RADREG_HESSIAN_JET_BINARY(+)
RADREG_HESSIAN_JET_BINARY(-)
RADREG_HESSIAN_JET_BINARY(*)
RADREG_HESSIAN_JET_BINARY(/)
#undef RADREG_HESSIAN_JET_BINARY
// Comparisons of the value, as Ceres' Jets compare.
#define RADREG_HESSIAN_JET_COMPARE(op)                                                                   \
  inline bool operator op(const HessianJet& x, const HessianJet& y) { return x.Value() op y.Value(); } \
  inline bool operator op(const HessianJet& x, double s) { return x.Value() op s; }                  \
  inline bool operator op(double s, const HessianJet& y) { return s op y.Value(); }
RADREG_HESSIAN_JET_COMPARE(<)
RADREG_HESSIAN_JET_COMPARE(>)
RADREG_HESSIAN_JET_COMPARE(<=)
RADREG_HESSIAN_JET_COMPARE(>=)
RADREG_HESSIAN_JET_COMPARE(==)
RADREG_HESSIAN_JET_COMPARE(!=)
#undef RADREG_HESSIAN_JET_COMPARE

inline HessianJet sqrt(const HessianJet& x) { return HessianJet(ceres::sqrt(x.j)); }
inline HessianJet sin(const HessianJet& x) { return HessianJet(ceres::sin(x.j)); }
inline HessianJet cos(const HessianJet& x) { return HessianJet(ceres::cos(x.j)); }
inline HessianJet atan2(const HessianJet& y, const HessianJet& x) { return HessianJet(ceres::atan2(y.j, x.j)); }
inline HessianJet abs(const HessianJet& x) { return x.Value() < 0.0 ? -x : x; }
inline HessianJet max(const HessianJet& x, const HessianJet& y) { return x.Value() >= y.Value() ? x : y; }
inline HessianJet min(const HessianJet& x, const HessianJet& y) { return x.Value() <= y.Value() ? x : y; }

// The value, as model/direction.h's ScalarPart and model/measurement.h's
// ScalarValue give it of a Jet (found by argument-dependent lookup).
inline double ScalarPart(const HessianJet& x) { return x.Value(); }
inline double ScalarValue(const HessianJet& x) { return x.Value(); }

}  // namespace radreg

namespace Eigen {

template <>
struct NumTraits<radreg::HessianJet> {
  using Real = radreg::HessianJet;
  using NonInteger = radreg::HessianJet;
  using Nested = radreg::HessianJet;
  using Literal = radreg::HessianJet;
  enum {
    IsComplex = 0,
    IsInteger = 0,
    IsSigned = 1,
    RequireInitialization = 1,
    ReadCost = 16,
    AddCost = 16,
    MulCost = 64,
  };
  static inline Real epsilon() { return Real(std::numeric_limits<double>::epsilon()); }
  static inline Real dummy_precision() { return Real(1e-12); }
  static inline Real highest() { return Real(std::numeric_limits<double>::max()); }
  static inline Real lowest() { return Real(-std::numeric_limits<double>::max()); }
  static inline int digits10() { return NumTraits<double>::digits10(); }
};

}  // namespace Eigen

#endif  // RADREG_RESIDUALS_HESSIAN_JET_H_
