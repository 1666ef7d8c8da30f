// The several-IMU EKF run (vehicle_ekf.h, RunVehicleEkf): every chain's IMU
// file streamed, the samples of all chains fed in time order, each chain's
// outputs in its own folder.
#include <chrono>
#include <filesystem>
#include <limits>
#include <memory>
#include <sstream>

#include "wheelins/core/imu_stream.h"
#include "wheelins/core/output_file.h"
#include "wheelins/ekf/vehicle_ekf.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/estimation/summary.h"
#include "wheelins/estimation/vehicle_geometry.h"

namespace wheelins {
namespace ekf {
namespace {

// One chain's IMU stream with its next sample on the vehicle clock.
struct ChainStream {
  std::unique_ptr<ImuStream> stream;
  double offset = 0.0;
  bool has = false;
  ImuSample next;
  bool after_gap = false;
  void Advance() {
    has = stream->Next(&next, &after_gap);
    if (has) next.t += offset;
  }
};

std::string Counts(const char* name, const UpdateCounts& c) {
  std::ostringstream os;
  os << c.accepted << " accepted, " << c.rejected << " rejected by the gate";
  if (c.forced > 0) os << ", " << c.forced << " forced";
  if (c.inflated > 0) os << ", " << c.inflated << " after inflation";
  if (c.degenerate > 0) os << ", " << c.degenerate << " degenerate";
  if (c.accepted > 0) os << ", mean NIS " << c.nis_sum / static_cast<double>(c.accepted);
  return std::string(name) + ": " + os.str();
}

std::string ChainSummary(const VehicleEkfChain& spec, const WheelInsFilter& f,
                         std::size_t epochs) {
  estimation::SummaryWriter w = estimation::SummaryWriter::Run(spec.run, "vehicle ekf (stacked)");
  const FilterStats& s = f.stats();
  w.Line("vehicle imu", spec.name);
  w.Span(s.imu_samples, s.first_time, s.last_time);
  w.Initialisation(s.alignment);
  w.Line("updates", Counts("wheel", s.wheel) + "; " + Counts("zupt", s.zupt) + "; " +
                        Counts("zihr", s.zihr));
  w.Line("gaps", std::to_string(s.gaps) + " (" + std::to_string(s.reacquisitions) +
                     " re-acquisitions)");
  w.Line("divergences", std::to_string(s.divergences.size()));
  w.Line("distance [m]", std::to_string(s.distance));
  w.Line("output epochs", std::to_string(epochs));
  return w.str();
}

std::string TieSummary(const VehicleEkf& v, const VehicleTieOptions& o) {
  std::ostringstream os;
  for (const VehicleTieCount& t : v.ties()) {
    os << "  rigid axle " << v.spec(t.a).name << " - " << v.spec(t.b).name << ": " << t.accepted
       << " ties accepted, " << t.rejected << " rejected by the gate";
    if (t.degenerate > 0) os << ", " << t.degenerate << " degenerate";
    if (t.bridges > 0) os << ", " << t.bridges << " of them at a re-acquisition (bridge ties)";
    if (t.accepted > 0) os << ", mean NIS " << t.nis_sum / static_cast<double>(t.accepted);
    os << ", largest lag " << t.max_lag << " s (max " << o.max_lag << " s), std "
       << o.position_std << " m, " << o.axle_std * kRadToDeg << " deg\n";
  }
  return os.str();
}

}  // namespace

VehicleEkfResult RunVehicleEkf(const std::vector<VehicleEkfChain>& chains,
                               const VehicleTieOptions& ties, const std::string& out_dir) {
  const auto t_start = std::chrono::steady_clock::now();
  VehicleEkf vehicle(chains, ties);
  const std::size_t n = vehicle.size();
  std::vector<ChainStream> streams(n);
  std::vector<std::unique_ptr<estimation::RunOutputs>> outputs;
  VehicleEkfResult result;
  result.chains.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    streams[i].stream = std::make_unique<ImuStream>(vehicle.spec(i).run.imu);
    streams[i].offset = vehicle.spec(i).time_offset;
    streams[i].Advance();
    VehicleEkfChainOutput& out = result.chains[i];
    out.name = vehicle.spec(i).name;
    out.out_dir = out_dir + "/" + out.name;
    std::filesystem::create_directories(out.out_dir);
    outputs.push_back(std::make_unique<estimation::RunOutputs>(out.out_dir));
  }
  vehicle.SetEpochCallback([&](std::size_t i, const WheelInsFilter& f) {
    outputs[i]->Write(FilterEpoch(f));
    result.chains[i].vehicle.push_back(f.Vehicle());
  });
  for (;;) {
    std::size_t next = n;
    double t = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
      if (streams[i].has && streams[i].next.t < t) {
        t = streams[i].next.t;
        next = i;
      }
    }
    if (next == n) break;
    vehicle.AddImu(next, streams[next].next, streams[next].after_gap);
    streams[next].Advance();
  }
  vehicle.Finish();

  std::ostringstream summary;
  summary << "vehicle ekf: " << n << " IMUs in one stacked EKF (ekf/vehicle_ekf.h)\n";
  for (std::size_t i = 0; i < n; ++i) {
    outputs[i]->Close();
    VehicleEkfChainOutput& out = result.chains[i];
    const WheelInsFilter& f = vehicle.filter(i);
    out.summary = ChainSummary(vehicle.spec(i), f, outputs[i]->epochs());
    out.events = f.stats().events;
    out.stats = f.stats();
    out.diverged = f.stats().Diverged();
    WriteTextFile(out.out_dir + "/summary.txt", out.summary);
    const Vec3& p = vehicle.spec(i).p_v_wheel;
    summary << "  imu " << out.name << ": " << vehicle.spec(i).run.config_path
            << ", wheel centre in v [" << p.x() << ", " << p.y() << ", " << p.z() << "] m, "
            << Counts("wheel", f.stats().wheel) << "; outputs in " << out.name << "/\n";
  }
  std::vector<estimation::ChainSpan> spans;
  for (std::size_t i = 0; i < n; ++i) {
    const FilterStats& s = vehicle.filter(i).stats();
    if (s.imu_samples > 0) spans.push_back({vehicle.spec(i).name, s.first_time, s.last_time});
  }
  summary << estimation::SpanNotes(spans);
  summary << TieSummary(vehicle, ties);
  result.ties = vehicle.ties();
  result.summary = summary.str();
  WriteTextFile(out_dir + "/summary.txt", result.summary);
  result.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  return result;
}

}  // namespace ekf
}  // namespace wheelins
