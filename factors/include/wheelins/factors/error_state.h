// The EKF error state, its perturbation convention, and the generic
// linearisation of any measurement model (model_state.h) by automatic
// differentiation.
//
// Frames, signs, units: wheelins/core/conventions.h.
//
// ---------------------------------------------------------------------------
// Layout (paper eq. 6): dx = [dr^n, dv^n, phi, d_bg, d_ba, d_sg, d_sa]
// ---------------------------------------------------------------------------
//   index  kPos = 0   dr^n   position of the IMU in n [m]
//          kVel = 3   dv^n   velocity of the IMU in n [m/s]
//          kAtt = 6   phi    attitude error, resolved in n [rad]
//          kBg  = 9   d_bg   gyro bias [rad/s]
//          kBa  = 12  d_ba   accel bias [m/s^2]
//          kSg  = 15  d_sg   gyro scale factor [-]
//          kSa  = 18  d_sa   accel scale factor [-]
//          kFull = 21
//          kNg  = 21  d_k    gyro axle coupling (2, optional) [rad]
//          kDimAxleCoupling = kMaxDim = 23
// The reduced states of paper Section IV-B are prefixes of the full one, so
// the indices never move:
//   23  full + gyro axle coupling  (has_bias, has_scale, has_axle_coupling)
//   21  full                       (has_bias, has_scale)
//   15  no scale factors   [dr dv phi bg ba]      (has_bias)
//    9  no IMU errors      [dr dv phi]
// States that a layout does not hold are fixed at their current estimate.
//
// Gyro axle coupling (conventions.h, "IMU errors"; conventions.md, "Two
// facts of a spinning wheel"): the gyro reads (I + diag(s_g) + N) w + b_g,
// and the column of N along the spin axis puts N a omega_spin (25-40 rad/s
// on a car) on the two other axes. The two optional states d_k, k = 0, 1,
// perturb N by
//   N = N_hat + sum_k d_k D_k,   D_k = u_k a^T        (AxleCoupling)
// with a the nominal axle in b (C_w0_b^T e_x) and u_0, u_1 unit vectors
// perpendicular to it. For an axle along IMU axis j (a = +-e_j: every
// layout with the axle on an IMU axis, either side) u_k = sign(a_j) e_i,
// i the two other axes in increasing order, so D_k = e_i e_j^T and d_k is
// the element N(i, j) itself; for an axle between the IMU axes u_k are
// those axes made perpendicular to a (Gram-Schmidt), so d_k still carries
// the whole first-order coupling of the spin rate.
//
// ---------------------------------------------------------------------------
// Perturbation: x_true = x_hat (+) dx  (dx is the CORRECTION of the estimate)
// ---------------------------------------------------------------------------
//   p_n   = p_n_hat + dr
//   v_n   = v_n_hat + dv
//   C_n_b = Exp(phi) C_n_b_hat       (phi in n, left side; to first order
//                                     C_n_b_hat = (I - [phi x]) C_n_b, the
//                                     phi-angle model of conventions.h)
//   bg = bg_hat + d_bg, ba = ba_hat + d_ba, sg = sg_hat + d_sg, sa = sa_hat + d_sa
//   ng = ng_hat + sum_k d_k D_k                                  (kNg)
// Closed-loop feedback applies exactly this operation (ApplyCorrection) and
// resets dx to 0.
// Note the sign against the paper: the paper's dr, dv are "estimate minus
// truth" (Shin's convention) while its phi has the sign used here; so this
// layer's H has the paper's sign in the dv (and dr) columns and the opposite
// sign in the phi column (see docs/models.md and the test
// FactorsWheelNhc.HandDerivedPaperJacobianMatchesAutodiff in
// tests/test_factors_kinematics.cc).
//
// Linearisation: with a model residual r(x) = h(x) - z (predicted minus
// measured, not whitened),
//   r(x_hat (+) dx) ~= r(x_hat) + H dx,   H = d r / d dx at dx = 0,
// computed by ceres::Jet forward-mode differentiation. The EKF innovation is
// y = -r(x_hat) and the correction dx = K y. Optionally the Jacobian with
// respect to the installation parameters (calibration),
//   dq = [d_lever_arm_b (3), d_mount_pitch, d_mount_heading, d_radius_scale]
// (indices kInstLever, kInstMountPitch, kInstMountHeading, kInstRadiusScale),
// additive on ModelInstallation, is computed at the same time.
#pragma once

#include <ceres/jet.h>

#include <Eigen/Core>
#include <stdexcept>
#include <string>

#include "wheelins/core/types.h"
#include "wheelins/factors/model_state.h"

namespace wheelins {
namespace factors {

// Error-state indices (paper eq. 6).
constexpr int kPos = 0;
constexpr int kVel = 3;
constexpr int kAtt = 6;
constexpr int kBg = 9;
constexpr int kBa = 12;
constexpr int kSg = 15;
constexpr int kSa = 18;
constexpr int kFull = 21;
// Optional gyro axle coupling (AxleCoupling), after the full state.
constexpr int kNg = 21;
constexpr int kNgDim = 2;
constexpr int kDimAxleCoupling = kFull + kNgDim;  // 23
constexpr int kMaxDim = kDimAxleCoupling;         // the largest layout
// Reduced dimensions (paper Section IV-B).
constexpr int kDimNoScale = 15;  // [dr dv phi bg ba]
constexpr int kDimNav = 9;       // [dr dv phi]

// Installation-parameter indices (calibration Jacobian).
constexpr int kInstLever = 0;
constexpr int kInstMountPitch = 3;
constexpr int kInstMountHeading = 4;
constexpr int kInstRadiusScale = 5;
constexpr int kInstDim = 6;

// The directions D_k = u_k a^T of the gyro axle-coupling states (header).
struct AxleCoupling {
  Vec3 axle_b = Vec3::UnitX();                     // a: unit nominal axle in b
  Vec3 across_b[kNgDim] = {Vec3::UnitY(), Vec3::UnitZ()};  // u_0, u_1
  int axle_axis = 0;                               // j: the IMU axis nearest a
  int across_axis[kNgDim] = {1, 2};                // the two other axes, increasing

  // dN / d d_k.
  Mat3 Direction(int k) const { return across_b[k] * axle_b.transpose(); }

  // For a nominal axle direction in b (need not be unit; non-zero).
  static AxleCoupling ForAxle(const Vec3& nominal_axle_b) {
    AxleCoupling c;
    c.axle_b = nominal_axle_b.normalized();
    c.axle_b.cwiseAbs().maxCoeff(&c.axle_axis);
    const double sign = c.axle_b(c.axle_axis) < 0.0 ? -1.0 : 1.0;
    int k = 0;
    for (int i = 0; i < 3; ++i) {
      if (i != c.axle_axis) c.across_axis[k++] = i;
    }
    for (k = 0; k < kNgDim; ++k) {
      Vec3 u = Vec3::Unit(c.across_axis[k]);
      u -= u.dot(c.axle_b) * c.axle_b;
      if (k == 1) u -= u.dot(c.across_b[0]) * c.across_b[0];
      c.across_b[k] = sign * u.normalized();
    }
    return c;
  }
};

// Which states an EKF carries; the layout is a prefix of the largest one.
struct ErrorStateLayout {
  int dim = kFull;
  bool has_bias = true;   // d_bg, d_ba at kBg, kBa
  bool has_scale = true;  // d_sg, d_sa at kSg, kSa
  bool has_axle_coupling = false;  // d_k at kNg (only with the full 21)
  AxleCoupling coupling;           // its directions (has_axle_coupling)

  static ErrorStateLayout Full() { return Prefix(kFull, true, true); }
  static ErrorStateLayout NoScale() { return Prefix(kDimNoScale, true, false); }
  static ErrorStateLayout NavOnly() { return Prefix(kDimNav, false, false); }
  // The full state plus the gyro axle coupling of a nominal axle in b
  // (WheelInstallation::C_w0_b^T e_x).
  static ErrorStateLayout WithAxleCoupling(const Vec3& nominal_axle_b) {
    ErrorStateLayout l = Full();
    l.dim = kDimAxleCoupling;
    l.has_axle_coupling = true;
    l.coupling = AxleCoupling::ForAxle(nominal_axle_b);
    return l;
  }
  static bool IsValidDim(int d) { return d == kFull || d == kDimNoScale || d == kDimNav; }
  // Layout for a configured dimension 21, 15 or 9; std::invalid_argument
  // otherwise (the configuration reader reports it as an InputError).
  static ErrorStateLayout FromDim(int d) {
    if (d == kFull) return Full();
    if (d == kDimNoScale) return NoScale();
    if (d == kDimNav) return NavOnly();
    throw std::invalid_argument("error-state dimension must be 21, 15 or 9, got " +
                                std::to_string(d));
  }

 private:
  static ErrorStateLayout Prefix(int dim, bool bias, bool scale) {
    ErrorStateLayout l;
    l.dim = dim;
    l.has_bias = bias;
    l.has_scale = scale;
    return l;
  }
};

// x_hat (+) dx as a ModelState<T>: dx holds layout.dim values (any scalar T,
// e.g. double or ceres::Jet); states outside the layout keep x_hat.
template <typename T>
ModelState<T> PerturbState(const NavState& x_hat, const ImuErrors& e_hat, const T* dx,
                           const ErrorStateLayout& layout) {
  using V3 = Eigen::Map<const Vec3T<T>>;
  ModelState<T> m = ModelState<T>::FromNav(x_hat, e_hat);
  m.p_n += V3(dx + kPos);
  m.v_n += V3(dx + kVel);
  m.C_n_b = ExpSO3<T>(V3(dx + kAtt)) * m.C_n_b;
  if (layout.has_bias) {
    m.bg += V3(dx + kBg);
    m.ba += V3(dx + kBa);
  }
  if (layout.has_scale) {
    m.sg += V3(dx + kSg);
    m.sa += V3(dx + kSa);
  }
  if (layout.has_axle_coupling) {
    for (int k = 0; k < kNgDim; ++k) m.ng += dx[kNg + k] * layout.coupling.Direction(k).cast<T>();
    m.has_ng = true;
  }
  return m;
}

// q_hat (+) dq, dq = [d_lever (3), d_mount_pitch, d_mount_heading, d_radius_scale].
template <typename T>
ModelInstallation<T> PerturbInstallation(const WheelInstallation& inst, const T* dq) {
  ModelInstallation<T> m = ModelInstallation<T>::FromInstallation(inst);
  m.lever_arm_b += Eigen::Map<const Vec3T<T>>(dq + kInstLever);
  m.mount_pitch += dq[kInstMountPitch];
  m.mount_heading += dq[kInstMountHeading];
  m.radius_scale += dq[kInstRadiusScale];
  return m;
}

// Closed-loop feedback: x <- x (+) dx (dx of layout.dim values), in double.
inline void ApplyCorrection(const Eigen::VectorXd& dx, const ErrorStateLayout& layout,
                            NavState* x, ImuErrors* e) {
  x->p_n += dx.segment<3>(kPos);
  x->v_n += dx.segment<3>(kVel);
  x->q_n_b = Quat(ExpSO3<double>(dx.segment<3>(kAtt)) * x->C_n_b()).normalized();
  if (layout.has_bias) {
    e->bg += dx.segment<3>(kBg);
    e->ba += dx.segment<3>(kBa);
  }
  if (layout.has_scale) {
    e->sg += dx.segment<3>(kSg);
    e->sa += dx.segment<3>(kSa);
  }
  if (layout.has_axle_coupling) {
    for (int k = 0; k < kNgDim; ++k) e->ng += dx(kNg + k) * layout.coupling.Direction(k);
  }
}

// x_hat (+) dx at dx = 0 as Jets seeded with the derivative lanes
// [lane0, lane0 + layout.dim) of dx: the same first-order values and derivatives
// as PerturbState<Jet> (d C_n_b / d phi_k = [e_k x] C_n_b_hat, since
// Exp(phi) = I + [phi x] + O(phi^2)), without the Jet arithmetic of
// ExpSO3 and of the products. States outside the layout get no lanes.
// J must have at least lane0 + layout.dim lanes (std::logic_error otherwise).
template <typename J>
ModelState<J> SeededState(const NavState& x_hat, const ImuErrors& e_hat,
                          const ErrorStateLayout& layout, int lane0 = 0) {
  if (lane0 + layout.dim > J::DIMENSION) {
    throw std::logic_error("SeededState: the Jet has fewer lanes than the layout's " +
                           std::to_string(layout.dim) + " states");
  }
  ModelState<J> m;
  const auto seed = [lane0](const Vec3& value, int index, bool active) {
    Vec3T<J> out;
    for (int i = 0; i < 3; ++i) {
      out(i) = active ? J(value(i), lane0 + index + i) : J(value(i));
    }
    return out;
  };
  m.p_n = seed(x_hat.p_n, kPos, true);
  m.v_n = seed(x_hat.v_n, kVel, true);
  m.bg = seed(e_hat.bg, kBg, layout.has_bias);
  m.ba = seed(e_hat.ba, kBa, layout.has_bias);
  m.sg = seed(e_hat.sg, kSg, layout.has_scale);
  m.sa = seed(e_hat.sa, kSa, layout.has_scale);
  const Mat3 C = x_hat.C_n_b();
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.C_n_b(i, j) = J(C(i, j));
  }
  for (int k = 0; k < 3; ++k) {
    const Mat3 dC = Skew<double>(Vec3::Unit(k)) * C;
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) m.C_n_b(i, j).v(lane0 + kAtt + k) = dC(i, j);
    }
  }
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.ng(i, j) = J(e_hat.ng(i, j));
  }
  m.has_ng = !e_hat.ng.isZero(0.0);
  if (layout.has_axle_coupling) {
    for (int k = 0; k < kNgDim; ++k) {
      const Mat3 D = layout.coupling.Direction(k);
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) m.ng(i, j).v(lane0 + kNg + k) = D(i, j);
      }
    }
    m.has_ng = true;
  }
  return m;
}

template <class Model>
using ResidualVector = Eigen::Matrix<double, Model::kResidualDim, 1>;
template <class Model>
using StateJacobian = Eigen::Matrix<double, Model::kResidualDim, Eigen::Dynamic>;
template <class Model>
using InstallationJacobian = Eigen::Matrix<double, Model::kResidualDim, kInstDim>;

// The model's residual at x_hat, no Jacobian. Returns the model's status.
template <class Model>
bool EvaluateResidual(const Model& model, const NavState& x_hat, const ImuErrors& e_hat,
                      const WheelInstallation& inst, ResidualVector<Model>* residual) {
  const ModelState<double> x = ModelState<double>::FromNav(x_hat, e_hat);
  const ModelInstallation<double> q = ModelInstallation<double>::FromInstallation(inst);
  return model(x, q, residual->data());
}

// Residual and H = d r / d dx (Model::kResidualDim x layout.dim) at dx = 0,
// and, if H_inst is given, d r / d dq (Model::kResidualDim x kInstDim).
// One forward-mode pass with ceres::Jet (kMaxDim or kMaxDim + kInstDim
// derivative lanes; lanes beyond layout.dim stay zero), the
// state seeded by SeededState (equal to PerturbState<Jet> to first order;
// test_factors_error_state checks it).
// Returns false (outputs untouched) when the model reports a degenerate
// geometry (e.g. a vertical axle).
template <class Model>
bool Linearize(const Model& model, const NavState& x_hat, const ImuErrors& e_hat,
               const WheelInstallation& inst, const ErrorStateLayout& layout,
               ResidualVector<Model>* residual, StateJacobian<Model>* H_x,
               InstallationJacobian<Model>* H_inst = nullptr) {
  constexpr int kR = Model::kResidualDim;
  if (H_inst == nullptr) {
    using J = ceres::Jet<double, kMaxDim>;
    const ModelState<J> x = SeededState<J>(x_hat, e_hat, layout);
    const ModelInstallation<J> q = ModelInstallation<J>::FromInstallation(inst);
    J r[kR];
    if (!model(x, q, r)) return false;
    H_x->resize(kR, layout.dim);
    for (int k = 0; k < kR; ++k) {
      (*residual)(k) = r[k].a;
      H_x->row(k) = r[k].v.head(layout.dim).transpose();
    }
    return true;
  }
  using J = ceres::Jet<double, kMaxDim + kInstDim>;
  J dq[kInstDim];
  for (int i = 0; i < kInstDim; ++i) dq[i] = J(0.0, kMaxDim + i);
  const ModelState<J> x = SeededState<J>(x_hat, e_hat, layout);
  const ModelInstallation<J> q = PerturbInstallation<J>(inst, dq);
  J r[kR];
  if (!model(x, q, r)) return false;
  H_x->resize(kR, layout.dim);
  for (int k = 0; k < kR; ++k) {
    (*residual)(k) = r[k].a;
    H_x->row(k) = r[k].v.head(layout.dim).transpose();
    H_inst->row(k) = r[k].v.template segment<kInstDim>(kMaxDim).transpose();
  }
  return true;
}

// The same for a pair model (a model over two IMUs' states, e.g.
// rigid_axle.h: operator()(a, ia, b, ib, residual)): residual and
// H_a = d r / d dx_a (kResidualDim x layout_a.dim), H_b = d r / d dx_b
// (kResidualDim x layout_b.dim) at dx_a = dx_b = 0, each state seeded by
// SeededState on its own lanes (A's [0, kMaxDim), B's [kMaxDim, 2 kMaxDim))
// of one forward-mode pass; the installations are held constant. Returns
// false (outputs untouched) when the model reports a degenerate geometry.
struct PairSide {
  const NavState& nav;
  const ImuErrors& errors;
  const WheelInstallation& installation;
  const ErrorStateLayout& layout;
};
template <class Model>
bool LinearizePair(const Model& model, const PairSide& a, const PairSide& b,
                   ResidualVector<Model>* residual, StateJacobian<Model>* H_a,
                   StateJacobian<Model>* H_b) {
  constexpr int kR = Model::kResidualDim;
  using J = ceres::Jet<double, 2 * kMaxDim>;
  const ModelState<J> xa = SeededState<J>(a.nav, a.errors, a.layout, 0);
  const ModelState<J> xb = SeededState<J>(b.nav, b.errors, b.layout, kMaxDim);
  J r[kR];
  if (!model(xa, ModelInstallation<J>::FromInstallation(a.installation), xb,
             ModelInstallation<J>::FromInstallation(b.installation), r)) {
    return false;
  }
  H_a->resize(kR, a.layout.dim);
  H_b->resize(kR, b.layout.dim);
  for (int k = 0; k < kR; ++k) {
    (*residual)(k) = r[k].a;
    H_a->row(k) = r[k].v.head(a.layout.dim).transpose();
    H_b->row(k) = r[k].v.segment(kMaxDim, b.layout.dim).transpose();
  }
  return true;
}

// Convenience form: returns H (kResidualDim x layout.dim) and fills
// `residual` (may be null). Throws std::runtime_error if the model reports a
// degenerate geometry; use Linearize() to handle that case without throwing.
template <class Model>
StateJacobian<Model> ErrorStateJacobian(const Model& model, const NavState& x_hat,
                                        const ImuErrors& e_hat,
                                        const WheelInstallation& inst,
                                        const ErrorStateLayout& layout,
                                        ResidualVector<Model>* residual) {
  ResidualVector<Model> r;
  StateJacobian<Model> H;
  if (!Linearize(model, x_hat, e_hat, inst, layout, &r, &H)) {
    throw std::runtime_error("measurement model: degenerate geometry at t = " +
                             std::to_string(x_hat.t));
  }
  if (residual != nullptr) *residual = r;
  return H;
}

// Same, with the installation Jacobian d r / d dq (calibration).
template <class Model>
StateJacobian<Model> ErrorStateJacobian(const Model& model, const NavState& x_hat,
                                        const ImuErrors& e_hat,
                                        const WheelInstallation& inst,
                                        const ErrorStateLayout& layout,
                                        ResidualVector<Model>* residual,
                                        InstallationJacobian<Model>* H_inst) {
  ResidualVector<Model> r;
  StateJacobian<Model> H;
  if (!Linearize(model, x_hat, e_hat, inst, layout, &r, &H, H_inst)) {
    throw std::runtime_error("measurement model: degenerate geometry at t = " +
                             std::to_string(x_hat.t));
  }
  if (residual != nullptr) *residual = r;
  return H;
}

}  // namespace factors
}  // namespace wheelins
