// GNSS position aiding through the measurement registry (frontend/
// registry.h): the `gnss:` section of a run config, the stream of antenna
// fixes it reads, and the kind "GNSS position" that the EKF gates and the
// smoothers down-weight with their own robust loss. The model is
// factors/gnss_position.h; docs/gnss.md is the user's guide.
//
// Section `gnss:` (docs/config.md, "GNSS"):
//   path             the fixes, the GNSS text file of KF-GINS / OB_GINS
//                    (wheelins/core/gnss_io.h): t lat lon h std_n std_e std_d
//   lever_arm        [m] the antenna: from the wheel centre in the vehicle
//                    frame v (lever_arm_frame vehicle, Wheel-IMU runs), or
//                    from the IMU in b (lever_arm_frame imu: a body IMU,
//                    the odometer mode); default [0, 0, 0]
//   lever_arm_frame  vehicle | imu; default vehicle, imu in the odometer mode
//   origin           [lat deg, lon deg, h m] of the local NED frame n of
//                    every output (and of initial.position); default the
//                    first fix
//   outages          epochs not used (wheelins/core/outage_schedule.h): a
//                    schedule {length, period, first[, count]} [s] after the
//                    run's first IMU sample, or a list of [start, end] times
//   loss, loss_scale the smoothers' robust loss on the GNSS factors: none |
//                    huber | cauchy (default huber), scale in sigma (1.0)
//   std_scale        the file's stds multiplied by this (default 1)
// The EKF gates every fix by the chi-square test of ekf.gate_probability
// (chi2(3): 21.1 at the default 0.9999) and counts the rejected ones; the
// window and the batch take every fix (smoother.use_rejected_updates) with
// the loss above.
//
// Epochs: a fix at t_g is applied at the first IMU sample t >= t_g with the
// model's dt = t - t_g. Fixes before the first IMU sample, more than
// kMaxLag before the sample that reaches them (inside an IMU gap) or inside
// an outage are not used; the run's summary counts each (Report) and
// gnss_outages.txt lists the outages applied (WriteFiles).
//
// Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include <string>

#include "wheelins/core/geodesy.h"
#include "wheelins/frontend/registry.h"

namespace wheelins {
namespace gnss {

// Longest lag between a fix and the IMU sample that applies it [s].
constexpr double kMaxLag = 0.1;

// The kind, registered in the program's registry on first use (and at
// static initialisation when the gnss_registration object library is
// linked, as the apps do): name "GNSS position", count key "gnss",
// section "gnss".
const frontend::MeasurementKind& GnssKind();

// The registration (for a registry of one's own, e.g. a test).
frontend::MeasurementRegistration GnssRegistration();

// A GNSS file outside a config's gnss: section (wheelins_calibrate
// --reference, docs/calibration.md): the source of its fixes with the
// antenna at `lever_arm_v` from the wheel centre in v, the local NED origin
// `origin` (nullptr: the first fix), the file's std, no outages, the
// default loss. `track` (if not null): every fix's antenna position in that
// n frame as p_wheel_n (velocity zero), e.g. for a span check or an initial
// heading. InputError from ReadGnssFile (file, line, column), or for a file
// without epochs.
std::shared_ptr<frontend::MeasurementSource> OpenGnssFile(const std::string& path,
                                                          const Vec3& lever_arm_v,
                                                          const Geodetic* origin,
                                                          const RunConfig& run, TruthSeries* track);

}  // namespace gnss
}  // namespace wheelins
