// Registers the GNSS kind at static initialisation (gnss_source.h): an
// object library linked into the programs, so that the linker keeps it.
#include "wheelins/gnss/gnss_source.h"

namespace wheelins {
namespace gnss {
namespace {
[[maybe_unused]] const frontend::MeasurementKind& kRegistered = GnssKind();
}  // namespace
}  // namespace gnss
}  // namespace wheelins
