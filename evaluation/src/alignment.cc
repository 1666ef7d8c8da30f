// Alignment of an estimate to the reference (see wheelins/evaluation/alignment.h).
#include "wheelins/evaluation/alignment.h"

#include <glog/logging.h>

#include <Eigen/SVD>
#include <cmath>

#include "wheelins/core/error.h"

namespace wheelins {
namespace evaluation {
namespace {

// Relative size of the second singular value of the position covariance
// below which the positions count as collinear for the SE(3) fit.
constexpr double kCollinearRatio = 1e-9;

Alignment StartAlignment(const Association& a) {
  const AssociatedEpoch& e0 = a.epochs.front();
  Alignment al;
  al.mode = AlignmentMode::kStart;
  al.yaw = WrapPi(e0.heading_ref - e0.heading_est);
  if (std::abs(al.yaw) > kStartHeadingWarning)
    LOG(WARNING) << "start alignment: the estimate's initial vehicle heading differs from the "
                    "reference's by "
                 << al.yaw * kRadToDeg
                 << " deg; is the estimate's heading that of the vehicle (frame of the file)?";
  al.R = Rz(al.yaw);
  al.t = e0.p_ref_n - al.R * e0.p_est_n;
  return al;
}

Alignment YawAlignment(const Association& a) {
  const AssociatedEpoch& e0 = a.epochs.front();
  double cross = 0.0, dot = 0.0;
  for (const AssociatedEpoch& e : a.epochs) {
    const Eigen::Vector2d ai = (e.p_est_n - e0.p_est_n).head<2>();
    const Eigen::Vector2d bi = (e.p_ref_n - e0.p_ref_n).head<2>();
    cross += ai.x() * bi.y() - ai.y() * bi.x();
    dot += ai.dot(bi);
  }
  Alignment al;
  al.mode = AlignmentMode::kYaw;
  al.yaw = (cross == 0.0 && dot == 0.0) ? 0.0 : std::atan2(cross, dot);
  al.R = Rz(al.yaw);
  al.t = e0.p_ref_n - al.R * e0.p_est_n;
  return al;
}

Alignment Se3Alignment(const Association& a) {
  const double n = static_cast<double>(a.epochs.size());
  Vec3 m_est = Vec3::Zero(), m_ref = Vec3::Zero();
  for (const AssociatedEpoch& e : a.epochs) {
    m_est += e.p_est_n;
    m_ref += e.p_ref_n;
  }
  m_est /= n;
  m_ref /= n;
  Mat3 sigma = Mat3::Zero();
  for (const AssociatedEpoch& e : a.epochs)
    sigma += (e.p_ref_n - m_ref) * (e.p_est_n - m_est).transpose();
  sigma /= n;
  Eigen::JacobiSVD<Mat3> svd(sigma, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Mat3 U = svd.matrixU();
  const Mat3 V = svd.matrixV();
  Vec3 s = Vec3::Ones();
  s.z() = (U * V.transpose()).determinant() < 0.0 ? -1.0 : 1.0;
  Alignment al;
  al.mode = AlignmentMode::kSe3;
  al.R = U * s.asDiagonal() * V.transpose();
  al.t = m_ref - al.R * m_est;
  al.yaw = Heading<double>(al.R);
  const Vec3 sv = svd.singularValues();
  al.degenerate = !(sv(1) > kCollinearRatio * sv(0));
  if (al.degenerate)
    LOG(WARNING) << "SE(3) fit: the positions are (nearly) collinear; the rotation about "
                    "their line is undetermined";
  return al;
}

}  // namespace

Alignment ComputeAlignment(const Association& association, AlignmentMode mode) {
  if (association.epochs.empty())
    throw InputError("", "", "alignment: no associated epochs");
  switch (mode) {
    case AlignmentMode::kNone:
      return Alignment{};
    case AlignmentMode::kStart:
      return StartAlignment(association);
    case AlignmentMode::kYaw:
      return YawAlignment(association);
    case AlignmentMode::kSe3:
      return Se3Alignment(association);
  }
  return Alignment{};
}

void ApplyAlignment(const Alignment& alignment, Association* association) {
  for (AssociatedEpoch& e : association->epochs) {
    e.p_est_n = alignment.R * e.p_est_n + alignment.t;
    e.heading_est = WrapPi(e.heading_est + alignment.yaw);
  }
}

AlignmentMode ParseAlignmentMode(const std::string& word, const std::string& source) {
  if (word == "none") return AlignmentMode::kNone;
  if (word == "start") return AlignmentMode::kStart;
  if (word == "yaw") return AlignmentMode::kYaw;
  if (word == "se3") return AlignmentMode::kSe3;
  throw InputError(source, "", "alignment mode '" + word + "': expected none, start, yaw or se3");
}

std::string AlignmentModeName(AlignmentMode mode) {
  switch (mode) {
    case AlignmentMode::kNone:
      return "none";
    case AlignmentMode::kStart:
      return "start";
    case AlignmentMode::kYaw:
      return "yaw";
    case AlignmentMode::kSe3:
      return "se3";
  }
  return "none";
}

}  // namespace evaluation
}  // namespace wheelins
