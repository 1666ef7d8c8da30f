// The sliding window's failure diagnostics (sliding_window.h "Failures"):
// the first factor of the window that cannot be evaluated or is not finite,
// and Ceres' message of a failed solve with a parameter-block address named
// as the node's state it is. The rest of the window is in sliding_window.cc.
#include <ceres/ceres.h>

#include <cstdint>
#include <string>
#include <vector>

#include "wheelins/smoother/graph_factors.h"
#include "wheelins/smoother/sliding_window.h"
#include "window_node.h"

namespace wheelins {
namespace smoother {

std::string SlidingWindowSmoother::DescribeSolverMessage(const std::string& message) const {
  std::string text = message.substr(0, message.find('\n'));
  if (!text.empty() && text.back() == '.') text.pop_back();  // the caller goes on with "; "
  // "ParameterBlock: 0x55d0cbe67c30 with size 3 has at least one invalid value."
  const std::string key = "ParameterBlock: ";
  const std::size_t at = text.find(key);
  if (at == std::string::npos) return text;
  const std::size_t begin = at + key.size();
  std::size_t end = text.find(' ', begin);
  if (end == std::string::npos) end = text.size();
  std::string block = "a node state";
  try {
    const auto address = static_cast<std::uintptr_t>(std::stoull(text.substr(begin, end - begin), nullptr, 16));
    for (const auto& n : nodes_) {
      const std::vector<double*> blocks = Blocks(n.get());
      for (std::size_t i = 0; i < blocks.size(); ++i) {
        if (reinterpret_cast<std::uintptr_t>(blocks[i]) == address)
          block = std::string(kNodeBlocks[i].name) + " of the node at " + GraphTimeString(n->node.t);
      }
    }
  } catch (const std::exception&) {
    // Not an address: the generic name.
  }
  const std::string size_part = " with size ";
  std::size_t after = end;
  if (text.compare(end, size_part.size(), size_part) == 0) after = text.find(' ', end + size_part.size());
  if (after == std::string::npos) after = text.size();
  return text.substr(0, at) + block + text.substr(after);
}

std::string SlidingWindowSmoother::FindBadFactor() const {
  std::vector<ceres::ResidualBlockId> ids;
  problem_->GetResidualBlocks(&ids);
  std::vector<double> r;
  for (ceres::ResidualBlockId id : ids) {
    const ceres::CostFunction* c = problem_->GetCostFunctionForResidualBlock(id);
    r.assign(static_cast<std::size_t>(c->num_residuals()), 0.0);
    double cost = 0.0;
    const auto it = labels_.find(c);
    const std::string name = it == labels_.end() ? "a factor" : it->second;
    if (!problem_->EvaluateResidualBlock(id, false, &cost, r.data(), nullptr)) {
      return name + " cannot be evaluated";
    }
    if (!std::isfinite(cost)) return name + " has a non-finite (NaN/Inf) residual";
  }
  return "";
}

}  // namespace smoother
}  // namespace wheelins
