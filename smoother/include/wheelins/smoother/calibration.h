// Offline calibration of the wheel IMU's installation (docs/calibration.md,
// issue 10): the full-batch smoother (batch_smoother.h) with the
// installation blocks free -- lever arm l^b (3), mount pitch and heading (2),
// radius scale (1) -- through factors::ModelCostWithInstallation on every
// wheel-speed/NHC factor, optionally with a reference trajectory of the
// wheel centre (factors::ReferencePositionCost: its origin offset o^n and,
// with estimate_time_offset, the reference clock's offset t_d).
//
// Steps:
//  1. Closed-form initial guess (estimation/wheel_geometry.h): the mount
//     angles from the gyro's spin axis, the lever arm in the wheel plane from
//     the centripetal acceleration; the radius is the config's.
//  2. The batch graph with the guess as the run's installation (EKF front
//     end, nodes, IMU factors) and the installation blocks free. The wheel
//     factors take the gyro of the latest sample at each update
//     (speed_window_s = 0; the run's updates.speed_window, 0.1 s by default,
//     stays for wheelins_run): a window average of the wheel gyro keeps the
//     spin (along the axle) but averages the vehicle's yaw and roll rates,
//     which rotate with the wheel, towards zero and turns them about the
//     axle, so the term omega x l^b loses the yaw rate x axle lever arm that
//     makes the axle component observable. The speed row compares the wheel speed with the wheel
//     centre's speed in the wheel plane (speed_in_wheel_plane, wheel_nhc.h;
//     the run's updates.wheel_speed_in_wheel_plane stays for wheelins_run):
//     the paper's level row is short by V (1 - cos theta) on a slope, which
//     biases the radius low. By default (kAuto) only with a reference: the
//     row needs the vertical velocity, which without one only the weak
//     vertical NHC row constrains. Evidence for both choices:
//     docs/calibration.md "The wheel factors of the calibration". Each
//     block has a weak prior about the guess (CalibrationOptions: prior_*), so that a
//     direction the data cannot see stays at the guess instead of making
//     the problem singular.
//  3. With a reference: the reference interpolated (linearly) at each node
//     inside its span; the horizontal yaw between the initial run's wheel
//     centre and the reference is fitted first, over the reference's first
//     yaw_fit_distance metres (the initial run's heading drifts; docs/
//     calibration.md "Bad input"), and a misfit beyond max_yaw_misfit_deg is refused (axes not NED).
//  3b. The starting values of the nodes aligned to the reference
//     (align_guess, default on; issue 21). The front end is a dead-reckoning
//     EKF with the guessed installation: its heading walks and its track
//     drifts, while the reference factors ask the wheel centre to be within
//     reference_sigma (2 cm) of the reference at every node. Solving from
//     those nodes starts at a cost of 1e9-1e10, dominated by the reference
//     rows, and the heading walk has to be undone by Gauss-Newton through
//     thousands of chained nodes. Instead every matched node gets the
//     reference's wheel-centre position and velocity through the guessed
//     lever arm (p = p_ref - o^n - C_n_b l^b, v = v_ref - C_n_b (omega x
//     l^b)) and its attitude turned about the down axis by the local heading
//     error (the turn from the front end's wheel-centre velocity onto the
//     reference's, speed-weighted over heading_fit_distance of path, filled
//     in over stops); nodes outside the reference's span move rigidly with
//     the nearest matched one; o^n is taken over the first
//     origin_fit_distance of path, where the front end has not drifted yet.
//     Roll, pitch and the IMU errors stay the front end's (gravity
//     determines the first two). Chosen over the alternatives: aiding the
//     front end with the reference as position updates needs o^n and t_d
//     before the run and would add a second use of the reference in the
//     graph (batch_smoother.cc builds its factors from the EKF's updates);
//     coarse to fine (a loose reference_sigma first) keeps the heading
//     walk for the solver to undo and costs solves. The alignment is a
//     starting value only: the factors are unchanged, so it converges to
//     the same solution (tested on the smoke route) from a start whose
//     cost is that of the IMU and wheel rows against the guessed
//     installation. Figures: docs/calibration.md "Starting values".
//     GuessAlignment reports the front end's drift (largest horizontal
//     error over the reference's path).
//  4. Solve; the covariance of the calibration blocks with the navigation
//     states marginalised (the k x k block of the full problem's inverse
//     information). CalibrationOptions::covariance chooses:
//       kHac (default, "honest"): the HAC sandwich of hac_covariance.h --
//         the residuals' own level and their correlation over the nodes
//         (Newey-West, Bartlett kernel, Andrews' bandwidth unless
//         hac_bandwidth_s is set), since wheel slip, road roughness and
//         NHC wander make the wheel/NHC residuals far from white;
//       kWhite: the inverse Gauss-Newton information (ceres::Covariance's
//         numbers), right only for white noise at the configured level.
//     Both are reported (std, std_white). To the mount angles' variance
//     the chosen covariance adds gyro_nonorthogonality_deg^2: the gyro's
//     axis non-orthogonality N (not a state) tilts the spin axis it measures
//     by N's entries in the axle's column, an error of the mount that no
//     amount of data removes (evidence: docs/calibration.md "Uncertainty
//     and observability"). Default
//     0.05 deg (typical consumer MEMS after a factory calibration); enter
//     the datasheet's cross-axis sensitivity (e.g. 1 % = 0.57 deg) or 0.
//  5. Observability: the marginal information I = Cov^-1 (the chosen
//     covariance) minus the priors'
//     information is the data's information D; in prior-whitened units
//     W = Sp^1/2 D Sp^1/2 (Sp the prior covariance), an eigenvalue
//     lambda < unobservable_ratio means that the data tell less than
//     unobservable_ratio times what the prior says in that direction; the
//     parameters with a squared component > kUnobservableComponent in such
//     an eigenvector are listed as unobservable.
//  6. Weakly determined: a parameter not unobservable whose (honest) std
//     exceeds weak_lever_arm_std / weak_mount_std_deg / weak_radius_std
//     (defaults: a third of 3 mm, 0.1 deg, a third of 0.1 % -- the accuracy
//     asked of a calibration, so that the estimate's 3-sigma interval
//     cannot guarantee it) is listed in weakly_determined. The rule uses only
//     the reported std, never the truth; it is meaningful because the std
//     are checked honest (docs/calibration.md "Simulated results").
//  3g. A GNSS reference instead (calibration_gnss.cc, GnssReference): the
//     antenna's fixes (the KF-GINS file, gnss_io.h, converted to the run's
//     n by the caller's source, gnss/gnss_source.h) are position updates of
//     the front end (the EKF applies them as wheelins_run does with a gnss:
//     section), so the front end does not drift and its nodes are the
//     starting values (no step 3b, no origin offset: the fixes are in n;
//     no clock offset; gnss_front_end_updates false: the fixes are not
//     applied, for comparison). While the antenna lever arm is estimated the
//     front end's updates are loosened by prior_antenna_lever_arm_std (per
//     axis, added in quadrature to the file's std) so that a wrong starting
//     lever arm is not gated out. The reference factor at each epoch's node
//     is the GNSS position model (factors/gnss_position.h, the antenna
//     through the full vehicle frame, with the epoch's lag) as
//     factors::GnssLeverArmCost: installation blocks free, the antenna
//     lever arm l_ant^v a block (held constant when given; estimated with a
//     prior of prior_antenna_lever_arm_std about its start), sigma the
//     file's std or GnssReference::sigma. The batch's own factors of the
//     front end's GNSS updates stay in the graph at a weight of
//     kGnssGraphWeight (they make the nodes at the GNSS epochs; the
//     batch's graph has no block for the antenna lever arm).
// Errors (InputError): a reference that does not overlap the IMU span, a
// yaw misfit, a recording where the wheel never spins (nothing observable)
// or where every calibration parameter comes out unobservable.
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "wheelins/core/config.h"
#include "wheelins/core/imu_checks.h"
#include "wheelins/core/types.h"
#include "wheelins/frontend/navigator.h"
#include "wheelins/frontend/registry.h"
#include "wheelins/smoother/batch_smoother.h"
#include "wheelins/smoother/hac_covariance.h"
#include "wheelins/smoother/smoother_options.h"

namespace wheelins {
namespace smoother {

enum class CovarianceModel { kHac, kWhite };
// The wheel factors' speed row in the wheel plane: kAuto = with a reference.
enum class WheelPlaneSpeed { kAuto, kOn, kOff };

struct CalibrationOptions {
  bool estimate_time_offset = false;
  double reference_sigma = 0.02;      // [m] per axis, the reference's position noise
  double prior_lever_arm_std = 0.05;  // [m] per component, about the guess
  double prior_mount_std_deg = 5.0;   // [deg] per angle, about the guess
  double prior_radius_scale_std = 0.1;  // [-] about 1 (the config's radius)
  double prior_time_offset_std = 1.0;   // [s] about 0
  double prior_antenna_lever_arm_std = 1.0;  // [m] per component, about its start (step 3g)
  // Step 3g: the front end applies the GNSS fixes (false: their EKF std is
  // kUnaidedGnssStd, i.e. a dead-reckoning front end, for comparison).
  bool gnss_front_end_updates = true;
  double max_yaw_misfit_deg = 10.0;     // [deg] reference axes vs the run's n
  double yaw_fit_distance = 200.0;      // [m] of the reference's path used for the yaw check
  double unobservable_ratio = 10.0;     // [-] data / prior information (step 5)
  int min_reference_nodes = 10;         // nodes inside the reference span
  // Step 3b: the front end's nodes moved onto the reference before the
  // solve (false: solved from the front end's drifting nodes, as before).
  bool align_guess = true;
  double heading_fit_distance = 30.0;  // [m] of the reference's path per local yaw fit
  double origin_fit_distance = 5.0;    // [m] of the reference's first path for o^n
  bool closed_form_guess = true;        // step 1 (false: the config's installation)
  CovarianceModel covariance = CovarianceModel::kHac;  // step 4
  double hac_bandwidth_s = 0.0;  // [s] Bartlett bandwidth; <= 0: Andrews' plug-in (step 4)
  double speed_window_s = 0.0;   // [s] gyro window of the wheel factors; 0: the latest sample (step 2)
  WheelPlaneSpeed speed_in_wheel_plane = WheelPlaneSpeed::kAuto;  // step 2
  double gyro_nonorthogonality_deg = 0.05;  // [deg] std per axis pair, added to the mount (step 4)
  // Step 6: an observable parameter whose std exceeds these is listed as
  // weakly determined.
  double weak_lever_arm_std = 0.001;  // [m] per component
  double weak_mount_std_deg = 0.1;    // [deg]
  double weak_radius_std = 0.00033;   // [-] relative to the radius
};

// The `calibration:` section of a run config (docs/config.md): covariance
// (hac | white), hac_bandwidth [s], speed_window [s], gyro_nonorthogonality
// [deg], weak_lever_arm_std [m], weak_mount_std [deg], weak_radius_std [-].
// The other options are the app's flags.
CalibrationOptions ReadCalibrationOptions(const ConfigReader& section);

// Parameter indices of the calibration vector (CalibrationResult).
constexpr int kCalMountPitch = 0;
constexpr int kCalMountHeading = 1;
constexpr int kCalLever = 2;  // 3 entries
constexpr int kCalRadius = 5;
constexpr int kCalTimeOffset = 6;  // only with estimate_time_offset
constexpr int kCalInstallationSize = 6;
constexpr int kCalAntennaLever = 6;  // 3 entries, only with an estimated antenna lever arm
// Step 3g: the weight of the batch's own GNSS factors (their sigma divided by it).
constexpr double kGnssGraphWeight = 1e-6;
// Step 3g without the front end's GNSS updates: their std there [m].
constexpr double kUnaidedGnssStd = 1e6;
// Squared eigenvector component that names a parameter unobservable.
constexpr double kUnobservableComponent = 0.3;

// Step 3b: the front end's horizontal drift against the reference (before
// the alignment) and what the alignment did.
struct GuessAlignment {
  double max_error_m = 0.0;  // [m] largest horizontal error of the front end's wheel centre
  double distance_m = 0.0;   // [m] the reference's horizontal path over the matched nodes
  double drift = 0.0;        // [-] max_error_m / distance_m (the paper's drift rate, one increment)
  int aligned = 0;           // nodes moved (0: align_guess off)
  double max_heading_correction = 0.0;  // [rad] largest |yaw| applied to a node
};

struct CalibrationResult {
  WheelInstallation installation;  // the estimate (radius in wheel_radius)
  WheelInstallation guess;         // step 1
  double time_offset = 0.0;        // [s] t_d (reference + t_d = IMU)
  Eigen::Vector3d origin_offset = Eigen::Vector3d::Zero();  // o^n [m]
  // Names ("mount_pitch_deg", ..., "lever_arm_m[0]", "radius_m",
  // "time_offset_s"), values and std in those units, correlation.
  std::vector<std::string> names;
  Eigen::VectorXd value, std;  // std: the chosen covariance (step 4)
  Eigen::VectorXd std_white;   // the white-noise (Gauss-Newton) std, for comparison
  double hac_bandwidth_s = 0.0;      // bandwidth used [s]
  std::vector<ResidualKindStats> residual_kinds;  // mean square, lag-1 correlation
  Eigen::MatrixXd correlation;
  Eigen::VectorXd information_eigenvalues;  // of W (step 5), ascending
  std::vector<std::string> unobservable;
  std::vector<std::string> weakly_determined;  // step 6
  double initial_cost = 0.0, final_cost = 0.0;
  double yaw_misfit_deg = 0.0;  // step 3 (0 without a reference)
  GuessAlignment guess_alignment;  // step 3b (zero without a reference)
  int reference_nodes = 0;
  bool with_reference = false;
  std::string reference_format;  // "wheel_centre" or "gnss" (empty without a reference)
  // Step 3g: the antenna lever arm l_ant^v [m] (the estimate, or the value
  // given) and whether it was estimated (then in names/value/std at
  // kCalAntennaLever).
  Vec3 antenna_lever_arm_v = Vec3::Zero();
  bool antenna_lever_arm_estimated = false;
  std::string covariance_model;  // "hac" or "white" (step 4)
  std::string notes;  // what the data cannot see (self-calibration)
  double solve_seconds = 0.0, covariance_seconds = 0.0;
  int iterations = 0;        // solver iterations, all passes
  std::string termination;   // Ceres' termination type of the last pass
  std::size_t nodes = 0;
};

// The reference's file format (wheelins_calibrate --reference_format).
enum class ReferenceFormat { kAuto, kTruth, kTum, kGnss };
// "auto", "truth", "tum", "gnss"; InputError naming `flag` otherwise.
ReferenceFormat ParseReferenceFormat(const std::string& name, const std::string& flag);
// kAuto resolved from the file: a first line starting "# wheelins-truth"
// is kTruth; otherwise the first data line (not blank, not a '#' comment)
// decides by its field count (separated by spaces, tabs, commas or ';'): 8
// is TUM (t x y z qx qy qz qw), 7 or 13 the KF-GINS GNSS file (t lat lon h
// and the stds, gnss_io.h); anything else an InputError naming the file and
// the line.
ReferenceFormat DetectReferenceFormat(const std::string& path);
std::string ReferenceFormatName(ReferenceFormat format);

// Step 3g: a GNSS reference. `source`: the antenna's fixes in the run's n
// (gnss/gnss_source.h OpenGnssFile; the caller opens it: smoother/ does not
// link gnss/); `track`: the same fixes as positions (the span check, and
// the initial heading of a config without one); `lever_arm_v`: the antenna
// from the wheel centre in v [m], given or the start of the estimate;
// `sigma` > 0: the reference factors' std per axis [m] in place of the
// file's (the front end keeps the file's).
struct GnssReference {
  std::shared_ptr<frontend::MeasurementSource> source;
  TruthSeries track;
  Vec3 lever_arm_v = Vec3::Zero();
  bool estimate_lever_arm = false;
  double sigma = 0.0;
};

// The reference trajectory of the wheel centre: the project's truth file
// (first line "# wheelins-truth"; p_wheel_n, v_wheel_n) or TUM
// ("t x y z qx qy qz qw", velocity by central differences). InputError on a
// bad file.
TruthSeries ReadWheelCentreReference(const std::string& path);

// Steps 1-5. `reference` may be null (self-calibration); `reference_file`
// names it in messages. `progress`: the front end's and the solve's progress
// (batch_smoother.h BatchProgress; none by default).
// `navigator`: the front end's estimator (frontend/navigator.h; e.g. the
// EKF's options, ekf/navigator.h).
CalibrationResult Calibrate(const RunConfig& run, const frontend::NavigatorFactory& navigator,
                            const SmootherOptions& smoother_options,
                            const CalibrationOptions& options, const ImuData& imu,
                            const TruthSeries* reference, const std::string& reference_file,
                            const BatchProgress& progress = BatchProgress());

// The same against a GNSS reference (step 3g; reference_file names it).
CalibrationResult Calibrate(const RunConfig& run, const frontend::NavigatorFactory& navigator,
                            const SmootherOptions& smoother_options,
                            const CalibrationOptions& options, const ImuData& imu,
                            const GnssReference& gnss, const std::string& reference_file,
                            const BatchProgress& progress = BatchProgress());

// DIR/calibration.json (docs/calibration.md).
std::string CalibrationJson(const CalibrationResult& result);
// The input config with the estimates written in, in its own layout (native
// installation: or original MisalignAngle/WheelLA/Wheel_Radius), its paths
// made absolute so that the file works from any folder. Written checked
// (WriteTextFile): InputError naming the file and the reason on failure.
void WriteCalibratedConfig(const RunConfig& run, const CalibrationResult& result,
                           const std::string& out_path);

}  // namespace smoother
}  // namespace wheelins
