// Scoring against truth: association, alignment and metrics on hand-computed
// cases. Every expected figure is derived from the construction of the case
// (wheelins/evaluation/*.h state the formulas; conventions.h the frames).
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "wheelins/core/error.h"
#include "wheelins/evaluation/score.h"

namespace wheelins {
namespace evaluation {
namespace {

constexpr double kTight = 1e-9;  // [m], [rad], [-]: round-off only

// A straight run along heading psi at constant speed, one record every dt,
// wheel centre and IMU at the same point, distance = speed * t.
TruthSeries StraightTruth(double psi, double speed, double dt, int records) {
  TruthSeries truth(records);
  const Vec3 dir(std::cos(psi), std::sin(psi), 0.0);
  for (int i = 0; i < records; ++i) {
    TruthRecord& r = truth[i];
    r.t = i * dt;
    r.distance = speed * r.t;
    r.p_wheel_n = r.distance * dir;
    r.p_imu_n = r.p_wheel_n;
    r.v_wheel_n = speed * dir;
    r.rpy_vehicle = Vec3(0.0, 0.0, psi);
    r.rpy_imu = r.rpy_vehicle;
  }
  return truth;
}

// A vehicle trajectory point with heading psi (level vehicle).
TrajectoryPoint VehiclePoint(double t, const Vec3& p_n, double psi) {
  TrajectoryPoint p;
  p.t = t;
  p.p_n = p_n;
  p.q_n_x = Quat(Rz(psi));
  return p;
}

// The truth as an estimate (same epochs), positions and headings mapped.
template <typename PositionMap, typename HeadingMap>
Trajectory EstimateFrom(const TruthSeries& truth, PositionMap pos, HeadingMap heading) {
  Trajectory est;
  for (const TruthRecord& r : truth)
    est.push_back(VehiclePoint(r.t, pos(r), heading(r)));
  return est;
}

double Mean(const std::vector<double>& v) {
  double s = 0.0;
  for (double x : v) s += x;
  return s / v.size();
}
double PopulationStd(const std::vector<double>& v) {
  const double m = Mean(v);
  double s = 0.0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / v.size());
}

ScoreOptions NoAlignment() {
  ScoreOptions o;
  o.alignment = AlignmentMode::kNone;
  return o;
}

// 350 m straight at 2 m/s, a record every 0.5 s: distances are whole metres.
constexpr double kSpeed = 2.0;
constexpr double kDt = 0.5;
constexpr double kStepDistance = kSpeed * kDt;  // 1 m
constexpr int kRecords350m = 351;
constexpr double kRouteHeading = 30.0 * kDegToRad;

TEST(EvaluationMetrics, ConstantOffset) {
  const TruthSeries truth = StraightTruth(kRouteHeading, kSpeed, kDt, kRecords350m);
  const Vec3 offset(3.0, 4.0, 0.0);  // 5 m horizontal
  const double e = offset.head<2>().norm();
  const Trajectory est = EstimateFrom(
      truth, [&](const TruthRecord& r) { return Vec3(r.p_wheel_n + offset); },
      [](const TruthRecord& r) { return r.rpy_vehicle.z(); });
  const Scores s = Score(est, truth, NoAlignment());
  const double D = truth.back().distance;  // 350 m
  const double l = 100.0;
  ASSERT_EQ(s.drift.K(), static_cast<int>(std::floor(D / l)));  // 3 full increments
  std::vector<double> expected;
  for (int k = 1; k <= s.drift.K(); ++k) expected.push_back(e / (k * l));
  for (int k = 0; k < s.drift.K(); ++k) EXPECT_NEAR(s.drift.rates[k], expected[k], kTight);
  EXPECT_NEAR(s.drift.mean, Mean(expected), kTight);
  EXPECT_NEAR(s.drift.std, PopulationStd(expected), kTight);
  EXPECT_NEAR(s.horizontal.rms, e, kTight);
  EXPECT_NEAR(s.horizontal.max, e, kTight);
  EXPECT_NEAR(s.horizontal.final, e, kTight);
  EXPECT_NEAR(s.horizontal.final_fraction, e / D, kTight);
  EXPECT_NEAR(s.horizontal.distance, D, kTight);
  EXPECT_NEAR(s.heading.rms, 0.0, kTight);
  // A constant offset does not change relative poses: no KITTI drift.
  ASSERT_TRUE(s.kitti.valid());
  EXPECT_NEAR(s.kitti.translation, 0.0, kTight);
  EXPECT_NEAR(s.kitti.rotation, 0.0, kTight);

  // The paper's protocol takes the start position from the reference: the
  // offset is removed entirely.
  ScoreOptions start;
  start.alignment = AlignmentMode::kStart;
  const Scores a = Score(est, truth, start);
  EXPECT_NEAR(a.horizontal.max, 0.0, kTight);
  EXPECT_LT((a.alignment.t + offset).norm(), kTight);
  EXPECT_NEAR(a.alignment.yaw, 0.0, kTight);
}

TEST(EvaluationMetrics, StraightRunWithHeadingError) {
  const TruthSeries truth = StraightTruth(kRouteHeading, kSpeed, kDt, kRecords350m);
  const double delta = 2.0 * kDegToRad;  // initial heading error
  const Mat3 R = Rz(delta);
  const Trajectory est = EstimateFrom(
      truth, [&](const TruthRecord& r) { return Vec3(R * r.p_wheel_n); },
      [&](const TruthRecord& r) { return r.rpy_vehicle.z() + delta; });
  const Scores s = Score(est, truth, NoAlignment());
  // The error at distance d is the chord 2 d sin(delta/2): linear in d, so
  // every increment has the same drift rate 2 sin(delta/2).
  const double rate = 2.0 * std::sin(delta / 2.0);
  const double D = truth.back().distance;
  ASSERT_EQ(s.drift.K(), 3);
  for (double r : s.drift.rates) EXPECT_NEAR(r, rate, kTight);
  EXPECT_NEAR(s.drift.mean, rate, kTight);
  EXPECT_NEAR(s.drift.std, 0.0, kTight);
  EXPECT_NEAR(s.horizontal.max, rate * D, kTight);
  EXPECT_NEAR(s.horizontal.final, rate * D, kTight);
  // RMS of e_i = rate * d_i over d_i = 0, 1, ..., D (1 m steps).
  double sum2 = 0.0;
  for (const TruthRecord& r : truth) sum2 += std::pow(rate * r.distance, 2);
  EXPECT_NEAR(s.horizontal.rms, std::sqrt(sum2 / truth.size()), kTight);
  EXPECT_NEAR(s.heading.rms, delta, kTight);
  EXPECT_NEAR(s.heading.max, delta, kTight);
  // Rotated consistently (positions and heading): relative poses agree.
  EXPECT_NEAR(s.kitti.translation, 0.0, kTight);
  EXPECT_NEAR(s.kitti.rotation, 0.0, kTight);

  // Start alignment takes the initial heading from the reference.
  ScoreOptions start;
  start.alignment = AlignmentMode::kStart;
  const Scores a = Score(est, truth, start);
  EXPECT_NEAR(a.alignment.yaw, -delta, kTight);
  EXPECT_NEAR(a.horizontal.max, 0.0, 1e-9 * D);
  EXPECT_NEAR(a.heading.max, 0.0, kTight);
}

TEST(EvaluationMetrics, ScaleErrorOnePercentIsOnePercentDrift) {
  const TruthSeries truth = StraightTruth(kRouteHeading, kSpeed, kDt, kRecords350m);
  const double scale_error = 0.01;
  const Trajectory est = EstimateFrom(
      truth, [&](const TruthRecord& r) { return Vec3((1.0 + scale_error) * r.p_wheel_n); },
      [](const TruthRecord& r) { return r.rpy_vehicle.z(); });
  const Scores s = Score(est, truth, NoAlignment());
  ASSERT_EQ(s.drift.K(), 3);
  EXPECT_NEAR(s.drift.mean, scale_error, kTight);
  EXPECT_NEAR(s.drift.std, 0.0, kTight);
  EXPECT_NEAR(s.horizontal.final_fraction, scale_error, kTight);
  // KITTI: the devkit's end epoch is the first with d > d_f + L, one step
  // past L here, and the error is divided by L.
  for (const KittiLengthError& le : s.kitti.per_length) {
    if (le.segments == 0) continue;
    EXPECT_NEAR(le.translation, scale_error * (le.length + kStepDistance) / le.length, kTight)
        << le.length;
    EXPECT_NEAR(le.rotation, 0.0, kTight);
  }
}

TEST(EvaluationMetrics, FinalPartialIncrementIsNotScored) {
  const TruthSeries truth = StraightTruth(kRouteHeading, kSpeed, kDt, kRecords350m);
  const double tail_error = 50.0;   // [m], only past the last full increment
  const double last_full = 300.0;  // K l
  const Trajectory est = EstimateFrom(
      truth,
      [&](const TruthRecord& r) {
        return Vec3(r.p_wheel_n + (r.distance > last_full ? tail_error : 0.0) * Vec3::UnitX());
      },
      [](const TruthRecord& r) { return r.rpy_vehicle.z(); });
  const Scores s = Score(est, truth, NoAlignment());
  ASSERT_EQ(s.drift.K(), 3);
  for (double r : s.drift.rates) EXPECT_NEAR(r, 0.0, kTight);
  EXPECT_NEAR(s.horizontal.max, tail_error, kTight);  // but the tail counts here

  // A run shorter than one increment has no drift rate.
  const TruthSeries short_truth = StraightTruth(kRouteHeading, kSpeed, kDt, 50);
  const Trajectory short_est = EstimateFrom(
      short_truth, [](const TruthRecord& r) { return r.p_wheel_n; },
      [](const TruthRecord& r) { return r.rpy_vehicle.z(); });
  EXPECT_FALSE(Score(short_est, short_truth, NoAlignment()).drift.valid());
}

TEST(EvaluationMetrics, HeadingWrapAround) {
  // Reference heading at +179 deg, estimate at -179 deg: the error is 2 deg.
  const double psi_ref = 179.0 * kDegToRad;
  const double psi_est = -179.0 * kDegToRad;
  const double expected = WrapPi(psi_est - psi_ref);
  ASSERT_NEAR(std::abs(expected), 2.0 * kDegToRad, kTight);
  const TruthSeries truth = StraightTruth(psi_ref, kSpeed, kDt, 20);
  const Trajectory est = EstimateFrom(
      truth, [](const TruthRecord& r) { return r.p_wheel_n; },
      [&](const TruthRecord&) { return psi_est; });
  const Scores s = Score(est, truth, NoAlignment());
  EXPECT_NEAR(s.heading.rms, std::abs(expected), kTight);
  EXPECT_NEAR(s.heading.max, std::abs(expected), kTight);

  // Interpolation of the reference heading across +-180 deg takes the short
  // way: halfway between +179 and -179 deg is 180 deg, not 0.
  TruthSeries turning = StraightTruth(0.0, kSpeed, kDt, 2);
  turning[0].rpy_vehicle.z() = psi_ref;
  turning[1].rpy_vehicle.z() = -psi_ref;
  const Trajectory mid = {VehiclePoint(0.5 * kDt, Vec3::Zero(), kPi)};
  const Association a = Associate(mid, turning);
  ASSERT_EQ(a.epochs.size(), 1u);
  EXPECT_NEAR(WrapPi(a.epochs[0].heading_ref - kPi), 0.0, kTight);
}

// A circle of radius r (a curved route), started heading north, with a
// height profile so that it is not planar. Records every dt.
TruthSeries CircleTruth(double radius, double speed, double dt, int records, double climb) {
  TruthSeries truth(records);
  const double omega = speed / radius;
  for (int i = 0; i < records; ++i) {
    TruthRecord& r = truth[i];
    r.t = i * dt;
    const double a = omega * r.t;
    r.p_wheel_n = Vec3(radius * std::sin(a), radius * (1.0 - std::cos(a)), climb * std::sin(2 * a));
    r.p_imu_n = r.p_wheel_n;
    r.rpy_vehicle = Vec3(0.0, 0.0, WrapPi(a));
    r.distance = speed * r.t;
  }
  return truth;
}

TEST(EvaluationAlignment, YawFitAboutTheStartRecoversKnownRotation) {
  const TruthSeries truth = CircleTruth(40.0, kSpeed, kDt, 300, 0.0);
  const double theta = 25.0 * kDegToRad;  // estimate turned by theta about its start
  const Vec3 start_est(10.0, -7.0, 1.5);  // and started elsewhere
  const Vec3 p0 = truth.front().p_wheel_n;
  const Trajectory est = EstimateFrom(
      truth, [&](const TruthRecord& r) { return Vec3(start_est + Rz(theta) * (r.p_wheel_n - p0)); },
      [&](const TruthRecord& r) { return r.rpy_vehicle.z() + theta; });
  const Association assoc = Associate(est, truth);
  const Alignment al = ComputeAlignment(assoc, AlignmentMode::kYaw);
  EXPECT_NEAR(al.yaw, -theta, kTight);
  EXPECT_LT((al.R * start_est + al.t - p0).norm(), kTight);  // start point kept
  ScoreOptions o;
  o.alignment = AlignmentMode::kYaw;
  const Scores s = Score(assoc, o);
  EXPECT_NEAR(s.horizontal.max, 0.0, 1e-8);
  EXPECT_NEAR(s.heading.max, 0.0, kTight);
}

TEST(EvaluationAlignment, Se3FitRecoversKnownTransform) {
  const TruthSeries truth = CircleTruth(40.0, kSpeed, kDt, 300, 3.0);
  // p_ref = R0 p_est + t0.
  const Mat3 R0 = EulerToMatrix<double>(Vec3(2.0, -3.0, 40.0) * kDegToRad);
  const Vec3 t0(12.0, -5.0, 0.7);
  const Trajectory est = EstimateFrom(
      truth, [&](const TruthRecord& r) { return Vec3(R0.transpose() * (r.p_wheel_n - t0)); },
      [](const TruthRecord& r) { return r.rpy_vehicle.z(); });
  const Association assoc = Associate(est, truth);
  const Alignment al = ComputeAlignment(assoc, AlignmentMode::kSe3);
  EXPECT_FALSE(al.degenerate);
  EXPECT_LT((al.R - R0).norm(), 1e-9);
  EXPECT_LT((al.t - t0).norm(), 1e-8);
  EXPECT_NEAR(al.yaw, Heading<double>(R0), 1e-9);
  ScoreOptions o;
  o.alignment = AlignmentMode::kSe3;
  EXPECT_NEAR(Score(assoc, o).horizontal.max, 0.0, 1e-8);

  // Collinear positions leave the rotation about their line undetermined.
  const TruthSeries line = StraightTruth(kRouteHeading, kSpeed, kDt, 50);
  const Trajectory line_est = EstimateFrom(
      line, [](const TruthRecord& r) { return r.p_wheel_n; },
      [](const TruthRecord& r) { return r.rpy_vehicle.z(); });
  EXPECT_TRUE(ComputeAlignment(Associate(line_est, line), AlignmentMode::kSe3).degenerate);
}

TEST(EvaluationAssociation, DifferentRatesAndSpans) {
  // Truth at 10 Hz of a constant-velocity motion over [0, 20] s; the
  // estimate at 7 Hz over [-1, 25] s on the same motion. Linear
  // interpolation is exact for this motion.
  const double truth_dt = 0.1;
  const int truth_records = 201;
  const Vec3 v_n(1.5, -0.5, 0.1);
  TruthSeries truth(truth_records);
  for (int i = 0; i < truth_records; ++i) {
    truth[i].t = i * truth_dt;
    truth[i].p_wheel_n = v_n * truth[i].t;
    truth[i].p_imu_n = truth[i].p_wheel_n;
    truth[i].distance = v_n.norm() * truth[i].t;
  }
  const double est_rate = 7.0, est_start = -1.0, est_end = 25.0;
  Trajectory est;
  std::size_t expected_outside = 0;
  for (int k = 0; est_start + k / est_rate <= est_end; ++k) {
    const double t = est_start + k / est_rate;
    est.push_back(VehiclePoint(t, v_n * t, 0.0));
    if (t < truth.front().t || t > truth.back().t) ++expected_outside;
  }
  const Association a = Associate(est, truth);
  EXPECT_EQ(a.outside_span, expected_outside);
  EXPECT_EQ(a.epochs.size(), est.size() - expected_outside);
  EXPECT_FALSE(a.distance_from_positions);
  const double t_first = a.epochs.front().t;
  for (const AssociatedEpoch& e : a.epochs) {
    EXPECT_LT((e.p_ref_n - v_n * e.t).norm(), kTight);
    EXPECT_NEAR(e.distance_ref, v_n.norm() * (e.t - t_first), kTight);
  }

  // A truth without distances: the path length of the point is used.
  TruthSeries no_distance = truth;
  for (TruthRecord& r : no_distance) r.distance = 0.0;
  const Association b = Associate(est, no_distance);
  EXPECT_TRUE(b.distance_from_positions);
  for (const AssociatedEpoch& e : b.epochs)
    EXPECT_NEAR(e.distance_ref, v_n.norm() * (e.t - t_first), 1e-9);
}

// A circle of radius 10 m at 3 m/s, truth every truth_dt from t = 0.
TruthSeries CircleTruth(double truth_dt, int records) {
  const double radius = 10.0, speed = 3.0, w = speed / radius;
  TruthSeries truth(records);
  for (int i = 0; i < records; ++i) {
    TruthRecord& r = truth[i];
    r.t = i * truth_dt;
    r.p_wheel_n = radius * Vec3(std::sin(w * r.t), 1.0 - std::cos(w * r.t), 0.0);
    r.p_imu_n = r.p_wheel_n + Vec3(0.0, 0.0, -0.3);
    r.rpy_vehicle = Vec3(0.0, 0.0, WrapPi(w * r.t));
    r.distance = speed * r.t;
  }
  return truth;
}

// The streaming association (estimate epoch by epoch, truth read as
// needed) is the whole-series one: same epochs, same values, same counts,
// with a truth gap, epochs outside the span on both sides, and a truth
// without distances.
TEST(EvaluationAssociation, IncrementalEqualsWholeSeries) {
  TruthSeries truth = CircleTruth(0.05, 400);
  truth.erase(truth.begin() + 200, truth.begin() + 240);  // a 2 s gap
  for (const bool no_distance : {false, true}) {
    if (no_distance)
      for (TruthRecord& r : truth) r.distance = 0.0;
    Trajectory est;
    for (int k = 0; k < 300; ++k) {
      const double t = -0.5 + k * 0.0723;
      est.push_back(VehiclePoint(t, Vec3(0.01 * t, 0.0, 0.0), 0.3 * t));
    }
    const Association whole = Associate(est, truth);
    std::size_t next = 0;
    IncrementalAssociation inc(
        [&](TruthRecord* r) {
          if (next >= truth.size()) return false;
          *r = truth[next++];
          return true;
        },
        AssociationOptions());
    for (const TrajectoryPoint& p : est) inc.Add(p);
    const Association a = inc.Finish();
    ASSERT_EQ(a.epochs.size(), whole.epochs.size());
    EXPECT_GT(whole.outside_span, 0u);
    EXPECT_GT(whole.in_truth_gap, 0u);
    EXPECT_EQ(a.outside_span, whole.outside_span);
    EXPECT_EQ(a.in_truth_gap, whole.in_truth_gap);
    EXPECT_EQ(a.distance_from_positions, no_distance);
    EXPECT_EQ(a.distance_from_positions, whole.distance_from_positions);
    for (std::size_t i = 0; i < a.epochs.size(); ++i) {
      EXPECT_EQ(a.epochs[i].t, whole.epochs[i].t);
      EXPECT_LT((a.epochs[i].p_ref_n - whole.epochs[i].p_ref_n).norm(), kTight);
      EXPECT_NEAR(a.epochs[i].heading_ref, whole.epochs[i].heading_ref, kTight);
      EXPECT_NEAR(a.epochs[i].distance_ref, whole.epochs[i].distance_ref, kTight);
    }
  }
}

// Two estimates of one run, the second lagging the first by 5 s (the causal
// and the smoothed trajectory of the sliding window), associated with one
// truth that extends 20 s past them: each result is the whole-series one,
// every truth record is read once, and only about the lag of truth is held
// (not the tail: Finish() reads it in step).
TEST(EvaluationAssociation, SharedTruthIsReadOnceForTwoEstimates) {
  const double truth_dt = 0.02, est_dt = 0.01, lag = 5.0, est_end = 40.0;
  const TruthSeries truth = CircleTruth(truth_dt, 3001);  // 60 s
  Trajectory ahead, behind;
  for (int k = 0; k * est_dt <= est_end; ++k) {
    const double t = k * est_dt;
    ahead.push_back(VehiclePoint(t, Vec3(0.01 * t, 0.0, 0.0), 0.3 * t));
    behind.push_back(VehiclePoint(t, Vec3(0.0, -0.02 * t, 0.0), -0.1 * t));
  }
  std::size_t reads = 0;
  SharedTruthAssociation shared(
      [&](TruthRecord* r) {
        if (reads >= truth.size()) return false;
        *r = truth[reads++];
        return true;
      },
      AssociationOptions(), 2);
  const auto lagging = static_cast<std::size_t>(std::lround(lag / est_dt));
  for (std::size_t k = 0; k < ahead.size(); ++k) {
    shared.Add(0, ahead[k]);
    if (k >= lagging) shared.Add(1, behind[k - lagging]);
  }
  for (std::size_t k = ahead.size() - lagging; k < behind.size(); ++k) shared.Add(1, behind[k]);
  const std::vector<Association> both = shared.Finish();
  EXPECT_EQ(reads, truth.size());
  EXPECT_EQ(shared.truth_records(), truth.size());
  const double held_s = static_cast<double>(shared.max_held()) * truth_dt;
  EXPECT_LT(held_s, lag + 1.0) << shared.max_held() << " records held";
  EXPECT_GT(held_s, lag - 1.0) << shared.max_held() << " records held";
  ASSERT_EQ(both.size(), 2u);
  const std::vector<const Trajectory*> estimates = {&ahead, &behind};
  for (std::size_t e = 0; e < 2; ++e) {
    const Association whole = Associate(*estimates[e], truth);
    const Association& a = both[e];
    ASSERT_EQ(a.epochs.size(), whole.epochs.size()) << e;
    EXPECT_EQ(a.outside_span, whole.outside_span);
    EXPECT_EQ(a.distance_from_positions, whole.distance_from_positions);
    for (std::size_t i = 0; i < a.epochs.size(); ++i) {
      EXPECT_EQ(a.epochs[i].t, whole.epochs[i].t);
      EXPECT_EQ(a.epochs[i].p_est_n, whole.epochs[i].p_est_n);
      EXPECT_EQ(a.epochs[i].p_ref_n, whole.epochs[i].p_ref_n);
      EXPECT_EQ(a.epochs[i].heading_est, whole.epochs[i].heading_est);
      EXPECT_EQ(a.epochs[i].heading_ref, whole.epochs[i].heading_ref);
      EXPECT_EQ(a.epochs[i].distance_ref, whole.epochs[i].distance_ref);
    }
  }
}

// min_interval keeps an epoch only when it is at least that far after the
// last kept one: a 200 Hz estimate over 60 s scored every 0.1 s holds 601
// epochs, not 12 001, and its scores match the undecimated ones closely.
TEST(EvaluationAssociation, MinIntervalDecimatesTheScoredEpochs) {
  const TruthSeries truth = CircleTruth(0.02, 3001);  // 60 s at 50 Hz
  Trajectory est;
  const int samples = 12001;
  for (int k = 0; k < samples; ++k) {
    const double t = k * 0.005;
    const double psi = 0.3 * t;
    // A slowly growing position error (1 % of the distance) and heading error.
    est.push_back(VehiclePoint(t, 1.01 * 10.0 * Vec3(std::sin(psi), 1.0 - std::cos(psi), 0.0),
                               WrapPi(psi + 1e-3 * t)));
  }
  AssociationOptions o;
  o.min_interval = 0.1;
  const Association d = Associate(est, truth, o);
  const double span = est.back().t - est.front().t;
  const auto expected = static_cast<std::size_t>(std::floor(span / o.min_interval + 1e-9)) + 1;
  EXPECT_NEAR(static_cast<double>(d.epochs.size()), static_cast<double>(expected), 1.0);
  EXPECT_EQ(d.epochs.size() + d.decimated, est.size());
  for (std::size_t i = 1; i < d.epochs.size(); ++i)
    EXPECT_GE(d.epochs[i].t - d.epochs[i - 1].t, o.min_interval - 1e-6);
  const Scores all = Score(Associate(est, truth), NoAlignment());
  const Scores dec = Score(d, NoAlignment());
  EXPECT_NEAR(dec.drift.mean, all.drift.mean, 1e-3 * all.drift.mean);
  EXPECT_NEAR(dec.horizontal.rms, all.horizontal.rms, 1e-2 * all.horizontal.rms);
  EXPECT_NEAR(dec.heading.rms, all.heading.rms, 1e-2 * all.heading.rms);
  // wheelins_run and wheelins_score decimate by the same default.
  EXPECT_EQ(DefaultScoreOptions("no_such_file.nav").association.min_interval,
            kDefaultScoreInterval);
}

TEST(EvaluationAssociation, CurvedMotionInterpolationErrorWithinChordBound) {
  // Truth at 20 Hz on a circle, estimate at 13 Hz exactly on it: linear
  // interpolation is off by at most the chord sagitta r (1 - cos(w dt / 2)).
  const double radius = 10.0, speed = 3.0, truth_dt = 0.05;
  const TruthSeries truth = CircleTruth(radius, speed, truth_dt, 400, 0.0);
  const double omega = speed / radius;
  Trajectory est;
  for (double t = 0.0; t <= truth.back().t; t += 1.0 / 13.0)
    est.push_back(VehiclePoint(
        t, Vec3(radius * std::sin(omega * t), radius * (1.0 - std::cos(omega * t)), 0.0),
        omega * t));
  const Association a = Associate(est, truth);
  const double sagitta = radius * (1.0 - std::cos(omega * truth_dt / 2.0));
  double worst = 0.0;
  for (const AssociatedEpoch& e : a.epochs) {
    worst = std::max(worst, (e.p_est_n - e.p_ref_n).norm());
    EXPECT_NEAR(WrapPi(e.heading_est - e.heading_ref), 0.0, 1e-9);  // heading linear in t
  }
  EXPECT_LE(worst, sagitta * (1.0 + 1e-9));
  EXPECT_GT(worst, 0.0);
}

TEST(EvaluationAssociation, TruthGapIsNotInterpolated) {
  TruthSeries truth = StraightTruth(0.0, kSpeed, kDt, 40);
  const double gap = 5.0;  // [s], longer than max_truth_gap
  for (std::size_t i = 20; i < truth.size(); ++i) truth[i].t += gap;
  Trajectory est;
  std::size_t expected_in_gap = 0;
  for (double t = 0.0; t <= truth.back().t; t += 0.25) {
    est.push_back(VehiclePoint(t, Vec3::Zero(), 0.0));
    if (t > truth[19].t && t < truth[20].t) ++expected_in_gap;
  }
  AssociationOptions o;
  o.max_truth_gap = 1.0;
  ASSERT_GT(gap, o.max_truth_gap);
  const Association a = Associate(est, truth, o);
  EXPECT_EQ(a.in_truth_gap, expected_in_gap);
  EXPECT_EQ(a.epochs.size() + a.in_truth_gap + a.outside_span, est.size());
}

TEST(EvaluationAssociation, LeverArmAndTruthPoint) {
  TruthSeries truth = StraightTruth(0.0, kSpeed, kDt, 10);
  const Vec3 l_b(0.1, -0.2, 0.05);  // IMU -> wheel centre, in the estimate's frame
  const Mat3 C_n_b = EulerToMatrix<double>(Vec3(0.3, 0.1, 1.2));
  Trajectory est;
  for (TruthRecord& r : truth) {
    r.p_imu_n = r.p_wheel_n - C_n_b * l_b;
    TrajectoryPoint p;
    p.t = r.t;
    p.p_n = r.p_imu_n;
    p.q_n_x = Quat(C_n_b);
    est.push_back(p);
  }
  AssociationOptions imu;
  imu.truth_point = TruthPoint::kImu;
  for (const AssociatedEpoch& e : Associate(est, truth, imu).epochs)
    EXPECT_LT((e.p_est_n - e.p_ref_n).norm(), kTight);
  AssociationOptions wheel;
  wheel.lever_arm_x = l_b;
  for (const AssociatedEpoch& e : Associate(est, truth, wheel).epochs)
    EXPECT_LT((e.p_est_n - e.p_ref_n).norm(), kTight);
}

TEST(EvaluationAssociation, WheelImuVehicleHeading) {
  // C_n_b = C_n_v C_v_w Rx(alpha) C_w_b (conventions.h), any wheel angle,
  // vehicle pitch and mounting angles, both axle directions.
  for (AxleDirection axle : {AxleDirection::kRight, AxleDirection::kLeft}) {
    WheelInstallation inst;
    inst.axle = axle;
    inst.mount_pitch = 2.5 * kDegToRad;
    inst.mount_heading = -4.5 * kDegToRad;
    for (double psi : {-170.0, -45.0, 0.0, 90.0, 179.0})
      for (double alpha : {0.0, 1.0, 2.5, -3.0})
        for (double pitch : {0.0, 8.0}) {
          const Mat3 C_n_v = Rz(psi * kDegToRad) * Ry(pitch * kDegToRad);
          const Mat3 C_n_b = C_n_v * Rz(AxleYaw(axle)) * Rx(alpha) * inst.C_w_b();
          EXPECT_NEAR(WrapPi(WheelImuVehicleHeading(Quat(C_n_b), inst) - psi * kDegToRad), 0.0,
                      1e-9)
              << psi << " " << alpha << " " << pitch;
        }
  }
}

TEST(EvaluationKitti, SegmentCountAndHeadingDrift) {
  // 1000 m straight in 1 m steps; heading error growing at c rad/m with
  // exact positions.
  const int records = 1001;
  const TruthSeries truth = StraightTruth(kRouteHeading, kSpeed, kDt, records);
  const double c = 0.01 * kDegToRad;  // [rad/m]
  const Trajectory est = EstimateFrom(
      truth, [](const TruthRecord& r) { return r.p_wheel_n; },
      [&](const TruthRecord& r) { return r.rpy_vehicle.z() + c * r.distance; });
  KittiOptions o;  // starts every 10 m
  const KittiDrift k = KittiSegmentDrift(Associate(est, truth), o);
  const double D = truth.back().distance;
  int total = 0;
  for (const KittiLengthError& le : k.per_length) {
    // Start distances 0, 10, 20, ...; a segment needs an epoch past d_f + L.
    const int expected = static_cast<int>(std::ceil((D - le.length) / o.step_distance));
    EXPECT_EQ(le.segments, expected) << le.length;
    total += expected;
    // The rotation error is c (d_j - d_f) / L with d_j - d_f = L + 1 m.
    EXPECT_NEAR(le.rotation, c * (le.length + kStepDistance) / le.length, kTight);
    // The estimate's start heading is off by c d_f: the relative
    // translation is rotated by that angle. Mean of 2 sin(c d_f / 2) (L + 1) / L.
    double sum = 0.0;
    for (int s = 0; s < expected; ++s)
      sum += 2.0 * std::sin(c * s * o.step_distance / 2.0) * (le.length + kStepDistance) /
             le.length;
    EXPECT_NEAR(le.translation, sum / expected, kTight);
  }
  EXPECT_EQ(k.segments, total);

  // Accumulated distances that fall a hair short of the step multiples (as
  // path lengths of rounded positions do), within the relative tolerance at
  // 20 m and beyond but not at 10 m (where the start moves to 11 m): the
  // search terminates and finds one start per step. Lengths off the 1 m grid
  // keep segment ends away from ties.
  KittiOptions off_grid;
  off_grid.lengths = {95.0, 195.0, 295.0};
  const double shortfall = 1.5 * kDistanceTolerance * off_grid.step_distance;
  TruthSeries rounded = truth;
  for (std::size_t i = 10; i < rounded.size(); i += 10) rounded[i].distance -= shortfall;
  const KittiDrift kr = KittiSegmentDrift(Associate(est, rounded), off_grid);
  for (const KittiLengthError& le : kr.per_length) {
    // Starts every 10 m (one at 11 m); the end one step past d_f + L must exist.
    const int expected = static_cast<int>(
        std::floor((D - le.length - kStepDistance) / off_grid.step_distance)) + 1;
    EXPECT_EQ(le.segments, expected) << le.length;
  }

  // Frame stepping: every 100th epoch.
  KittiOptions frames;
  frames.step_frames = 100;
  const KittiDrift kf = KittiSegmentDrift(Associate(est, truth), frames);
  // Starts at d = 0, 100, ..., 1000 (1 m per epoch): (D - L) / 100 segments.
  EXPECT_EQ(kf.per_length.front().segments,
            static_cast<int>(std::ceil((D - frames.lengths.front()) / 100.0)));
}

TEST(EvaluationInput, BadInputNamesRecordAndKey) {
  const TruthSeries truth = StraightTruth(0.0, kSpeed, kDt, 10);
  Trajectory est = {VehiclePoint(0.0, Vec3::Zero(), 0.0), VehiclePoint(1.0, Vec3::Zero(), 0.0),
                    VehiclePoint(1.0, Vec3::Zero(), 0.0)};
  AssociationOptions o;
  o.estimate_name = "est.txt";
  try {
    Associate(est, truth, o);
    FAIL() << "repeated time not rejected";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "est.txt");
    EXPECT_EQ(e.where(), "record 2");
    EXPECT_NE(std::string(e.what()).find("key t"), std::string::npos);
  }
  est.pop_back();
  est[1].p_n.x() = std::nan("");
  EXPECT_THROW(Associate(est, truth, o), InputError);
  EXPECT_THROW(Associate(Trajectory{}, truth, o), InputError);
  // No overlap in time.
  const Trajectory late = {VehiclePoint(100.0, Vec3::Zero(), 0.0)};
  EXPECT_THROW(Associate(late, truth, o), InputError);
  // The i2Nav reference has no IMU fields (NaN): fine unless compared.
  TruthSeries nav = truth;
  for (TruthRecord& r : nav) r.p_imu_n = Vec3::Constant(std::nan(""));
  const Trajectory ok = {VehiclePoint(1.0, Vec3::Zero(), 0.0)};
  EXPECT_NO_THROW(Associate(ok, nav, o));
  o.truth_point = TruthPoint::kImu;
  EXPECT_THROW(Associate(ok, nav, o), InputError);
  EXPECT_THROW(ParseAlignmentMode("umeyama", "--align"), InputError);
  EXPECT_THROW(PaperDriftRate(Associate(ok, truth), 0.0), InputError);
}

TEST(EvaluationReport, JsonAndCsvCarryTheFiguresInPaperUnits) {
  const TruthSeries truth = StraightTruth(kRouteHeading, kSpeed, kDt, kRecords350m);
  const double scale_error = 0.01;
  const Trajectory est = EstimateFrom(
      truth, [&](const TruthRecord& r) { return Vec3((1.0 + scale_error) * r.p_wheel_n); },
      [](const TruthRecord& r) { return r.rpy_vehicle.z(); });
  const Scores s = Score(est, truth, NoAlignment());
  const std::string json = ToJson(s, "scaled");
  const std::string key = "\"drift_mean_pct\": ";
  const std::size_t at = json.find(key);
  ASSERT_NE(at, std::string::npos) << json;
  EXPECT_NEAR(std::stod(json.substr(at + key.size())), scale_error * 100.0, 1e-6);
  const auto count = [](const std::string& line) {
    int n = 1;
    for (char ch : line) n += ch == ',';
    return n;
  };
  EXPECT_EQ(count(CsvHeader()), count(CsvRow(s, "scaled")));
  const std::string table = FormatTable(s, "scaled");
  EXPECT_NE(table.find("drift rate MEAN"), std::string::npos);
  EXPECT_NE(table.find("K = 3"), std::string::npos);
}

}  // namespace
}  // namespace evaluation
}  // namespace wheelins
