// Import quality checks; what each one measures is in import_checks.h.
#include "wheelins/importers/import_checks.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "wheelins/importers/wid_trial.h"

namespace wheelins {
namespace importers {
namespace {

// A reference that stands still until this long after the IMU's standstill
// ends is flagged too (the 0.2 m motion threshold of FirstMotionTime is
// reached about 0.6 s after pulling away at 1 m/s^2; the IMU's end is the
// start of its first moving window).
constexpr double kReferenceMotionLag = 3.0;  // [s]

std::string Fmt(const char* format, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), format, a, b, c, d);
  return buf;
}

}  // namespace

ReferenceAtRest MeasureReferenceAtRest(const ImuSeries& imu, const Vec3& axle_b, double spin_bias,
                                       double radius, double offset, const TruthSeries& ref) {
  ReferenceAtRest out;
  if (imu.empty() || ref.size() < 2) return out;
  std::size_t k = 0;
  bool in_stretch = false;
  Vec3 stretch_start = Vec3::Zero();
  double stretch_t = 0.0;
  for (std::size_t i = 1; i < ref.size(); ++i) {
    const double t0 = ref[i - 1].t, t1 = ref[i].t;
    // Samples whose reference time falls in (t0, t1].
    while (k < imu.size() && imu[k].t - offset <= t0) ++k;
    double angle = 0.0;
    std::size_t n = 0;
    while (k < imu.size() && imu[k].t - offset <= t1) {
      angle += (axle_b.dot(imu[k].gyro) - spin_bias) * imu[k].dt;
      ++k;
      ++n;
    }
    const bool standing = n > 0 && radius * std::abs(angle) < kWheelAtRestDistance;
    if (!standing) {
      in_stretch = false;
      continue;
    }
    out.measured = true;
    out.time += t1 - t0;
    const double step = (ref[i].p_wheel_n - ref[i - 1].p_wheel_n).head<2>().norm();
    if (step > out.largest_step) {
      out.largest_step = step;
      out.largest_step_dt = t1 - t0;
      out.largest_step_t = t1;
    }
    if (!in_stretch) {
      in_stretch = true;
      stretch_start = ref[i - 1].p_wheel_n;
      stretch_t = t0;
    }
    const double d = (ref[i].p_wheel_n - stretch_start).head<2>().norm();
    if (d > out.displacement) {
      out.displacement = d;
      out.displacement_t = stretch_t;
    }
  }
  return out;
}

std::vector<ImportCheck> CheckImport(const WidImuImport& imp, double radius) {
  std::vector<ImportCheck> checks;
  const bool wheel = imp.kind == ImuKind::kWheel;
  const double L = imp.alignment.offset;  // t_ref = t_sensor - L
  {
    ImportCheck c{"standstill", true, ""};
    const estimation::ImuStandstill& s = imp.imu_standstill;
    if (imp.imu.samples.empty()) {
      c.ok = false;
      c.detail = "no IMU samples";
    } else if (!s.found) {
      c.ok = false;
      c.detail = "the IMU does not rest at its start: no static alignment "
                 "(initial.static_duration 0); configure initial.attitude_rpy";
    } else {
      const double imu_start_ref = imp.imu.samples.front().t - L;
      const double end_ref = s.end - L;
      c.detail = Fmt("IMU at rest for %.2f s from its first sample (t_ref %.2f .. %.2f s); "
                     "reference motion (0.2 m) from t_ref %.2f s",
                     s.end - imp.imu.samples.front().t, imu_start_ref, end_ref,
                     imp.first_motion_ref);
      if (imp.first_motion_ref < end_ref - kStandstillAgreement) {
        c.ok = false;
        c.detail += Fmt(": the reference moves %.2f s before the IMU (limit %.1f s; a creeping "
                        "reference or a wrong offset); the IMU's standstill is used",
                        end_ref - imp.first_motion_ref, kStandstillAgreement);
      } else if (imp.first_motion_ref > end_ref + kReferenceMotionLag) {
        c.ok = false;
        c.detail += Fmt(": the reference stands %.2f s after the IMU moves (limit %.1f s; a wrong "
                        "offset?)",
                        imp.first_motion_ref - end_ref, kReferenceMotionLag);
      }
    }
    checks.push_back(c);
  }
  if (wheel) {
    ImportCheck c{"reference_at_rest", true, ""};
    const ReferenceAtRest& r = imp.reference_at_rest;
    if (!r.measured) {
      c.detail = "the wheel never stands between two reference epochs: not measured";
    } else {
      c.detail = Fmt("while the wheel stands (%.1f s): largest net reference displacement %.3f m "
                     "(limit %.2f m, stretch from t_ref %.2f s), ",
                     r.time, r.displacement, kMaxReferenceDisplacementAtRest, r.displacement_t) +
                 Fmt("largest step %.3f m in %.2f s at t_ref %.2f s (limit %.2f m)",
                     r.largest_step, r.largest_step_dt, r.largest_step_t, kMaxReferenceStepAtRest);
      c.ok = r.displacement <= kMaxReferenceDisplacementAtRest &&
             r.largest_step <= kMaxReferenceStepAtRest;
      if (!c.ok) c.detail += ": the reference moves while the wheel stands (jumps, multipath?)";
    }
    checks.push_back(c);
  }
  if (wheel) {
    ImportCheck c{"radius", true, ""};
    const double implied = imp.implied_radius.radius;
    const double mismatch = radius > 0.0 ? implied / radius - 1.0 : 0.0;
    c.ok = implied > 0.0 && std::abs(mismatch) <= kMaxRadiusMismatch;
    c.detail = Fmt("implied %.4f m against the configured %.4f m: %+.1f %% (limit %.0f %%)",
                   implied, radius, 100.0 * mismatch, 100.0 * kMaxRadiusMismatch);
    if (!c.ok) c.detail += ": check --radius, the reference distance or the axle";
    checks.push_back(c);
  }
  {
    ImportCheck c{"alignment_halves", true, ""};
    const double d = imp.alignment.HalfDifference();
    c.ok = std::abs(d) <= kMaxAlignmentHalfDifference;
    c.detail = Fmt("offsets of the two halves %.3f / %.3f s differ by %.3f s (limit %.2f s)",
                   imp.alignment.offset_first_half, imp.alignment.offset_second_half, d,
                   kMaxAlignmentHalfDifference);
    if (!c.ok) c.detail += ": clock drift or a poor fit; the offset is uncertain";
    checks.push_back(c);
  }
  if (imp.kind == ImuKind::kBody) {
    ImportCheck c{"body_mount_fit", true, ""};
    const double r = imp.body_mount.fit_correlation;
    c.ok = imp.body_mount.valid && r >= kMinBodyMountCorrelation;
    c.detail = Fmt("forward-axis fit correlation %.3f (limit %.2f)", r, kMinBodyMountCorrelation);
    if (!c.ok) c.detail += ": C_v_b is approximate";
    checks.push_back(c);
  }
  return checks;
}

std::string FormatChecks(const std::vector<ImportCheck>& checks) {
  std::ostringstream os;
  int failed = 0;
  for (const ImportCheck& c : checks) failed += c.ok ? 0 : 1;
  os << "checks        " << checks.size() - failed << " ok, " << failed << " failed"
     << " (thresholds: docs/wid.md \"Checks\")\n";
  for (const ImportCheck& c : checks)
    os << "  " << (c.ok ? "ok   " : "FAIL ") << c.name << ": " << c.detail << "\n";
  return os.str();
}

}  // namespace importers
}  // namespace wheelins
