// Non-template parts of the measurement-model layer (wheelins/factors/).
// Conventions: wheelins/core/conventions.h.
#include "wheelins/factors/models.h"

namespace wheelins {
namespace factors {

// The layout helpers are inline; this translation unit checks that the
// public headers compile on their own.
static_assert(kFull == kSa + 3, "error-state layout: s_a is the last block of the paper's state");
static_assert(kNg == kFull && kMaxDim == kNg + kNgDim, "error-state layout: the axle coupling follows s_a");
static_assert(kDimNoScale == kSg, "15-state layout is the prefix before s_g");
static_assert(kDimNav == kBg, "9-state layout is the prefix before b_g");

}  // namespace factors
}  // namespace wheelins
