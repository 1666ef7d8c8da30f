// wheelins_run's several-IMU batch (vehicle_batch.h, RunVehicleBatch).
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <iomanip>
#include <sstream>
#include <thread>
#include <vector>

#include "wheelins/core/io.h"
#include "wheelins/estimation/outputs.h"
#include "wheelins/estimation/summary.h"
#include "wheelins/estimation/vehicle_geometry.h"
#include "wheelins/smoother/vehicle_batch.h"
#include "wheelins/smoother/vehicle_ties.h"

namespace wheelins {
namespace smoother {
namespace {

std::string VehicleSummary(const VehicleBatch& b, const RigidTieOptions& ties,
                           const std::vector<ImuData>& imu) {
  std::ostringstream os;
  os << "vehicle batch: " << b.size() << " IMUs in one graph (docs/vehicle.md)\n";
  std::vector<estimation::ChainSpan> spans;
  for (std::size_t i = 0; i < b.size() && i < imu.size(); ++i) {
    if (imu[i].samples.empty()) continue;
    spans.push_back({b.spec(i).name, imu[i].samples.front().t, imu[i].samples.back().t});
  }
  os << estimation::SpanNotes(spans);
  std::vector<VehicleChainSpec> specs;
  std::vector<std::string> nodes;
  std::vector<double> scale;
  for (std::size_t i = 0; i < b.size(); ++i) {
    specs.push_back(b.spec(i));
    nodes.push_back(std::to_string(b.chain(i).counts().nodes) + " nodes");
    scale.push_back(b.radius_scale(i));
  }
  os << VehicleChainLines(specs, nodes, scale, b.ties(), ties);
  const SolveReport& r = b.report();
  std::ostringstream cost;
  cost.precision(9);
  cost << r.initial_cost << " -> " << r.final_cost;
  os << "  solve: " << r.passes << " passes, " << r.iterations << " iterations, cost "
     << cost.str() << ", " << r.termination << "\n";
  return os.str();
}

}  // namespace

RigidTieOptions ReadRigidTieOptions(const ConfigReader& ties) {
  RigidTieOptions o;
  o.position_std = ties.Number("position_std", o.position_std, 1e-6, 10.0);
  o.axle_std = ties.Number("axle_std", o.axle_std * kRadToDeg, 1e-6, 90.0) * kDegToRad;
  o.max_lag = ties.Number("max_lag", o.max_lag, 0.0, 1.0);
  o.estimate_radius_ratio = ties.Bool("estimate_radius_ratio", o.estimate_radius_ratio);
  o.track_width_std = ties.Number("track_width_std", o.track_width_std, 0.0, 10.0);
  return o;
}

VehicleRunResult RunVehicleBatch(std::vector<VehicleChainSpec> chains,
                                 const SmootherOptions& options, const RigidTieOptions& ties,
                                 const std::string& out_dir, const BatchProgress& progress) {
  using Clock = std::chrono::steady_clock;
  const auto seconds_since = [](Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
  };
  const auto t_start = Clock::now();
  std::vector<ImuData> imu;
  imu.reserve(chains.size());
  for (const VehicleChainSpec& c : chains) {
    imu.push_back(ReadImu(c.run.imu));
  }
  std::vector<const ImuData*> views;
  for (const ImuData& d : imu) views.push_back(&d);
  VehicleBatch batch(std::move(chains), options, ties);
  batch.SetProgress(progress);
  const double read_seconds = seconds_since(t_start);
  const auto t_build = Clock::now();
  batch.Build(views);
  const double build_seconds = seconds_since(t_build);
  const auto t_solve = Clock::now();
  batch.Solve();
  const double solve_seconds = seconds_since(t_solve);
  const auto t_outputs = Clock::now();

  // Each chain's outputs into its own folder: one thread per chain (they
  // read only the solved batch).
  VehicleRunResult result;
  result.chains.resize(batch.size());
  std::vector<std::exception_ptr> failed(batch.size());
  const auto write = [&](std::size_t i) {
    try {
      const BatchSmoother& chain = batch.chain(i);
      VehicleChainOutput& out = result.chains[i];
      out.name = batch.spec(i).name;
      out.out_dir = out_dir + "/" + out.name;
      std::filesystem::create_directories(out.out_dir);
      estimation::RunOutputs outputs(out.out_dir);
      chain.Epochs([&](const estimation::OutputEpoch& e) {
        outputs.Write(e);
        out.vehicle.push_back(e.vehicle);
      });
      outputs.Close();
      out.summary = BatchSummary(chain, options, outputs.epochs());
      out.label = "batch " + estimation::ModeName(chain.mode()) + " " + out.name;
      out.events = chain.events();
    } catch (...) {
      failed[i] = std::current_exception();
    }
  };
  std::vector<std::thread> threads;
  for (std::size_t i = 1; i < batch.size(); ++i) threads.emplace_back(write, i);
  write(0);
  for (std::thread& t : threads) t.join();
  for (const std::exception_ptr& e : failed) {
    if (e) std::rethrow_exception(e);
  }
  result.summary = VehicleSummary(batch, ties, imu);
  const double outputs_seconds = seconds_since(t_outputs);
  const double seconds = seconds_since(t_start);
  // The phases (docs/vehicle.md "Speed"): the std is each chain's, inside
  // Solve (FinishSharedSolve).
  const SolveReport& r = batch.report();
  double std_seconds = 0.0;
  for (std::size_t i = 0; i < batch.size(); ++i) {
    std_seconds += batch.chain(i).report().covariance_seconds;
  }
  std::ostringstream timing;
  timing << "run time: " << seconds << " s (" << batch.size()
         << " front ends, the one solve and I/O); solver " << r.solve_seconds << " s\n"
         << "  IMU files read [s]: " << read_seconds << "\n"
         << "  front ends and graph [s]: " << build_seconds << "\n"
         << "  solve [s]: " << solve_seconds << " (Ceres " << r.solve_seconds
         << ": factor evaluation " << r.evaluation_seconds << ", linear solver "
         << r.linear_solver_seconds << "; std " << std_seconds << ")\n"
         << "  outputs [s]: " << outputs_seconds << "\n";
  result.timing = timing.str();
  return result;
}

}  // namespace smoother
}  // namespace wheelins
