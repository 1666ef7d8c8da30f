// NavigatorFactory (navigator.h).
#include "wheelins/frontend/navigator.h"

#include <stdexcept>

namespace wheelins {
namespace frontend {

std::unique_ptr<Navigator> NavigatorFactory::operator()(const RunConfig& run) const {
  if (!make_) throw std::logic_error("NavigatorFactory: no navigator given");
  return make_(run);
}

}  // namespace frontend
}  // namespace wheelins
