// Alignment of an estimate to the reference before scoring.
//
// Frames and units: wheelins/core/conventions.h (n = NED, SI, rad). An
// alignment is a rigid transform of the estimate,
//   p_aligned_n = R p_est_n + t,   psi_aligned = WrapPi(psi_est + Heading(R)),
// where Heading(R) = atan2(R(1,0), R(0,0)); the heading update is exact for a
// rotation about the vertical (kStart, kYaw) and first order for the small
// tilts an SE(3) fit may add.
//
// Modes (epoch 0 = the first associated epoch, a = estimate, r = reference):
//  kNone   nothing is changed (R = I, t = 0): the estimate is already
//          expressed in the reference frame.
//  kStart  the paper's protocol: start position and initial heading from the
//          reference, nothing fitted:
//            R = Rz(WrapPi(psi_r0 - psi_a0)),   t = p_r0 - R p_a0.
//          For an estimator initialised from the reference this is the
//          identity; a difference above kStartHeadingWarning is logged (it
//          usually means the estimate's heading is not the vehicle's).
//  kYaw    rotation about the vertical through the start point only (for real
//          data whose initial heading is uncertain); the start position comes
//          from the reference and only the angle theta is fitted,
//            R = Rz(theta),  t = p_r0 - R p_a0,
//          minimising sum_i |H (p_r,i - p_r0 - Rz(theta)(p_a,i - p_a0))|^2
//          over the horizontal components H: with a_i = H (p_a,i - p_a0),
//          b_i = H (p_r,i - p_r0) (north, east),
//            theta = atan2(sum_i (a_i x b_i)_z, sum_i a_i . b_i).
//  kSe3    least-squares rigid fit (Horn / Umeyama, no scale) of all
//          associated positions: minimises sum_i |p_r,i - R p_a,i - t|^2,
//          with centroids m_a, m_b and Sigma = 1/N sum (p_r,i - m_r)(p_a,i -
//          m_a)^T = U D V^T: R = U S V^T, S = diag(1, 1, det(U V^T)),
//          t = m_r - R m_a. Degenerate when the positions are (nearly)
//          collinear: then the rotation about the line is undetermined and
//          `degenerate` is set (logged).
#pragma once

#include <string>

#include "wheelins/evaluation/association.h"

namespace wheelins {
namespace evaluation {

enum class AlignmentMode { kNone, kStart, kYaw, kSe3 };

// |psi_r0 - psi_a0| above this [rad] is logged by kStart.
constexpr double kStartHeadingWarning = 30.0 * kDegToRad;

struct Alignment {
  AlignmentMode mode = AlignmentMode::kNone;
  Mat3 R = Mat3::Identity();  // rotates estimate coordinates into the reference's
  Vec3 t = Vec3::Zero();      // [m]
  double yaw = 0.0;           // Heading(R) [rad]
  bool degenerate = false;    // kSe3 on collinear positions (see above)
};

// Computes the alignment of `association` (estimate to reference).
Alignment ComputeAlignment(const Association& association, AlignmentMode mode);

// Applies it to the estimate side (p_est_n, heading_est) of every epoch.
void ApplyAlignment(const Alignment& alignment, Association* association);

// "none", "start", "yaw", "se3" <-> mode. ParseAlignmentMode throws
// InputError naming `source` (e.g. "--align") for another word.
AlignmentMode ParseAlignmentMode(const std::string& word, const std::string& source);
std::string AlignmentModeName(AlignmentMode mode);

}  // namespace evaluation
}  // namespace wheelins
