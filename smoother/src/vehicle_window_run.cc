// wheelins_run's several-IMU sliding window (vehicle_window.h,
// RunVehicleWindow): the chains' IMU files streamed in time order, each
// chain's outputs as the single window writes them, the summaries.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <memory>
#include <sstream>

#include "wheelins/core/imu_stream.h"
#include "wheelins/core/io.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/smoother/vehicle_window.h"

namespace wheelins {
namespace smoother {
namespace {

std::string VehicleWindowSummary(const VehicleWindow& v, const WindowOptions& window,
                                 const RigidTieOptions& ties) {
  std::ostringstream os;
  os << "vehicle sliding window: " << v.size() << " IMUs in one window of " << window.window
     << " s, one Ceres problem (docs/vehicle.md)\n";
  std::vector<VehicleChainSpec> specs;
  std::vector<std::string> nodes;
  std::vector<double> scale;
  for (std::size_t i = 0; i < v.size(); ++i) {
    specs.push_back(v.spec(i));
    nodes.push_back(std::to_string(v.chain(i).stats().nodes) + " nodes, " +
                    std::to_string(v.chain(i).stats().marginalizations) + " marginalised");
    scale.push_back(v.radius_scale(i));
  }
  os << VehicleChainLines(specs, nodes, scale, v.ties(), ties);
  const VehicleWindow::PriorCounts& pc = v.prior_counts();
  os << "  marginalization priors: " << pc.priors << ", " << pc.cross_chain
     << " over another chain's nodes too, " << pc.track_width << " over a track width\n";
  const WindowStats& st = v.solve_stats();
  os << "  joint solves: " << st.solves << ", " << st.iterations << " iterations, "
     << st.no_convergence << " ended at the iteration limit (smoother.window_iterations)\n";
  return os.str();
}

// One chain's files, as RunWindow writes them.
struct ChainFiles {
  explicit ChainFiles(const std::string& dir)
      : outputs(dir),
        smoothed(dir + "/traj_smoothed.txt", TrajectoryFormat::kWheelInsTraj),
        smoothed_vehicle(dir + "/vehicle_smoothed.txt", TrajectoryFormat::kWheelInsTraj) {}
  estimation::RunOutputs outputs;
  TrajectoryWriter smoothed, smoothed_vehicle;
};

}  // namespace

VehicleRunResult RunVehicleWindow(std::vector<VehicleChainSpec> chains,
                                  const SmootherOptions& options, const WindowOptions& window,
                                  const RigidTieOptions& ties, const std::string& out_dir) {
  const auto t_start = std::chrono::steady_clock::now();
  VehicleWindow v(std::move(chains), options, window, ties);
  const std::size_t n = v.size();
  VehicleRunResult result;
  result.chains.resize(n);
  std::vector<std::unique_ptr<ChainFiles>> files;
  std::vector<std::unique_ptr<ImuStream>> streams;
  for (std::size_t i = 0; i < n; ++i) {
    VehicleChainOutput& out = result.chains[i];
    out.name = v.spec(i).name;
    out.out_dir = out_dir + "/" + out.name;
    std::filesystem::create_directories(out.out_dir);
    files.push_back(std::make_unique<ChainFiles>(out.out_dir));
    ChainFiles& f = *files.back();
    v.chain(i).SetCausalSink([&f, &out](const estimation::OutputEpoch& e) {
      f.outputs.Write(e);
      out.vehicle.push_back(e.vehicle);
    });
    v.chain(i).SetSmoothedSink([&f, &out](const estimation::OutputEpoch& e) {
      estimation::CheckPlausibleEpoch(e);
      f.smoothed.Write(e.nav);
      f.smoothed_vehicle.Write(e.vehicle);
      out.vehicle_smoothed.push_back(e.vehicle);
    });
    streams.push_back(std::make_unique<ImuStream>(v.spec(i).run.imu));
  }
  std::vector<VehicleWindow::SampleSource> sources;
  for (const auto& stream : streams) {
    sources.push_back([s = stream.get()](ImuSample* x, bool* gap) { return s->Next(x, gap); });
  }
  v.Run(sources);
  for (std::size_t i = 0; i < n; ++i) {
    ChainFiles& f = *files[i];
    f.outputs.Close();
    f.smoothed.Close();
    f.smoothed_vehicle.Close();
    VehicleChainOutput& out = result.chains[i];
    out.summary =
        WindowSummary(v.chain(i), options, window, f.outputs.epochs(), f.smoothed.rows());
    out.label = "smoother " + estimation::ModeName(v.chain(i).mode()) + " " + out.name;
    out.events = v.chain(i).events();
  }
  result.summary = VehicleWindowSummary(v, window, ties);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t_start).count();
  result.timing = WindowTiming(v.chain(0), window, seconds);
  return result;
}

}  // namespace smoother
}  // namespace wheelins
