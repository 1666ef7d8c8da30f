// Pieces shared by the dataset writers (dataset_writer.cc: one wheel;
// vehicle_writer.cc: several wheel IMUs, wheel_imus). Not installed.
#pragma once

#include <sstream>
#include <string>

#include "wheelins/simulator/dataset_writer.h"

namespace wheelins::simulator::writer_internal {

std::string Num(double x);           // %.12g
std::string List(const Vec3& v);     // [x, y, z]
std::string Header(const SimulationConfig& c, const char* what);
void WriteText(const std::string& path, const std::string& text, WrittenFiles* out);
TruthSeries Decimate(const TruthSeries& t, const SimulationConfig& c);
// The mechanization and updates sections of a run config.
std::string SharedSections(const SimulationConfig& c);
// imu, truth, imu_noise, initial (the exact truth at the first sample) and
// the shared sections of a native run config.
std::string NativeCommon(const SimulationConfig& c, const Dataset& d, const SimulatedImu& imu,
                         const ImuErrorSpec& errors, const std::string& sensor,
                         const std::string& imu_file, const std::string& truth_file);
std::string InstallationYaml(const WheelInstallation& w);
// wheelins_original.yaml, if the installation is representable there.
void WriteOriginalConfig(const SimulationConfig& c, const Dataset& d, const WheelInstallation& w,
                         const ImuErrorSpec& errors, const std::string& path, WrittenFiles* out);
// A sensor_truth.yaml section: class, realised errors.
std::string ImuTruthYaml(const char* section, const std::string& sensor, const ImuErrorSpec& spec,
                         const SimulatedImu& imu);
// A run config's gnss section with the given lever arm and its comment line.
std::string GnssSection(const SimulationConfig& c, const Vec3& lever_arm, const char* frame_line);
// odometer.bin and the body IMU's files (if enabled); their sensor_truth sections.
void WriteBodyAndOdometer(const SimulationConfig& c, const Dataset& d, const std::string& dir,
                          std::ostringstream* truth, WrittenFiles* out);
// gnss.txt and gnss_truth.txt (if enabled); `reference` names the lever arm's origin.
void WriteGnss(const SimulationConfig& c, const Dataset& d, const std::string& dir,
               const char* reference, WrittenFiles* out);
void CountBytes(WrittenFiles* out);
void CreateFolder(const std::string& dir);  // InputError if it cannot be made

// The several-wheel layout (dataset_writer.h).
WrittenFiles WriteVehicleDataset(const SimulationConfig& c, const Dataset& d, const std::string& dir);

}  // namespace wheelins::simulator::writer_internal
