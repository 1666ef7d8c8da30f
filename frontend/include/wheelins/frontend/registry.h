// The open registry of measurements: a model of factors/ plus ONE
// registration reaches the EKF, the batch smoother and the sliding window,
// with no edit in ekf/ or smoother/ (docs/adding_a_factor.md, whose code is
// tests/extension/).
//
// A registration names
//   kind            its MeasurementKind (measurement.h): name, count key,
//                   the EKF's gating and inflation policy, the smoothers'
//                   robust loss;
//   section, keys   its config section (a top-level mapping of the run
//                   config, e.g. `baro:`) and the keys it may hold
//                   (OpenSources rejects any other, naming the file, the
//                   key and the kind's keys; `open` reads them through the
//                   ConfigReader, with its range checks);
//   open            the reader of its input stream: from the section and
//                   the run config it returns the MeasurementSource that
//                   the front end polls (it reads its file there, and
//                   throws InputError naming the file, line and key).
// A run opens the source of every registered kind whose section is in its
// config (OpenSources); a program hands them to its estimator
// (ekf::WheelInsFilter::AddSource, the smoothers' AddSource, which pass
// them to their front end). What a kind's measurement touches:
// measurement.h ("Blocks a measurement touches").
//
// Registering: at namespace scope of the extension's source file,
//   const frontend::MeasurementKind& kBaroKind =
//       frontend::MeasurementRegistry::Global().Register({...});
// (static initialisation; an object file linked into the program, not a
// static-library member the linker may drop).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "wheelins/core/config.h"
#include "wheelins/core/outage_schedule.h"
#include "wheelins/core/types.h"
#include "wheelins/frontend/measurement.h"

namespace wheelins {
namespace frontend {

// A stream of measurements of one kind. The front end calls Poll after the
// prediction of every IMU sample with that sample (raw: as the front end
// takes it, before any estimate's correction; `raw.t` its time): the source
// appends the measurements whose epochs are in (previous t, raw.t] (their
// Measurement::t is raw.t: a measurement is applied at the IMU sample that
// reaches its time, as the wheel updates are; a model that needs its own
// epoch carries it and the gyro, e.g. gnss_position.h). Called in time
// order; `raw.t` jumps across a gap. Sources are shared: the program that
// opened them keeps a reference to ask for Report and WriteFiles after
// the run.
class MeasurementSource {
 public:
  virtual ~MeasurementSource() = default;
  virtual void Poll(const ImuSample& raw, std::vector<std::shared_ptr<const Measurement>>* out) = 0;
  // The kind of its measurements (the estimators count them under it).
  virtual const MeasurementKind& kind() const = 0;
  // After the run: lines for the run's summary (what it read, used and
  // withheld; empty: nothing) and the files it writes beside the outputs
  // (e.g. the GNSS outages it applied; default none).
  virtual std::string Report() const { return {}; }
  virtual void WriteFiles(const std::string& /*out_dir*/) const {}
  // After the run: the intervals in which it withheld its measurements (an
  // outage protocol, e.g. gnss.outages; sorted), which a run scores apart.
  virtual std::vector<TimeInterval> Outages() const { return {}; }
};
using MeasurementSources = std::vector<std::shared_ptr<MeasurementSource>>;

struct MeasurementRegistration {
  MeasurementKind kind;
  std::string section;
  std::vector<std::string> keys;
  std::function<std::shared_ptr<MeasurementSource>(const ConfigReader& section,
                                                   const RunConfig& run,
                                                   const MeasurementKind& kind)>
      open;
};

class MeasurementRegistry {
 public:
  // The program's registry (the built-in kinds are not in it: the front end
  // makes them itself).
  static MeasurementRegistry& Global();
  // Registers a kind; returns the registry's own kind object (stable: the
  // registry never moves or removes it). Throws std::invalid_argument for a
  // name or section already registered, an empty name or section, or no
  // open function.
  const MeasurementKind& Register(MeasurementRegistration registration);
  // nullptr when none.
  const MeasurementRegistration* FindSection(const std::string& section) const;
  std::vector<const MeasurementRegistration*> registrations() const;
  // The sections of every registration (the run config's module sections,
  // LoadRunConfig).
  std::vector<std::string> sections() const;

 private:
  std::vector<std::unique_ptr<MeasurementRegistration>> entries_;
};

// The sources of every registered kind whose section `root` has, in
// registration order.
MeasurementSources OpenSources(
    const ConfigReader& root, const RunConfig& run,
    const MeasurementRegistry& registry = MeasurementRegistry::Global());

// The sources' reports (MeasurementSource::Report) one after another, and
// their files written into out_dir (WriteFiles).
std::string SourceReports(const MeasurementSources& sources);
void WriteSourceFiles(const MeasurementSources& sources, const std::string& out_dir);
// The outages of every source (MeasurementSource::Outages), merged and sorted.
std::vector<TimeInterval> SourceOutages(const MeasurementSources& sources);

}  // namespace frontend
}  // namespace wheelins
