// All measurement models of the shared layer, the error-state linearisation
// and the Ceres adapter. Frames, signs, units: wheelins/core/conventions.h.
#pragma once

#include "wheelins/factors/cost.h"
#include "wheelins/factors/error_state.h"
#include "wheelins/factors/gnss_position.h"
#include "wheelins/factors/wheel_centre_position.h"
#include "wheelins/factors/odo_nhc.h"
#include "wheelins/factors/wheel_nhc.h"
#include "wheelins/factors/zihr.h"
#include "wheelins/factors/zupt.h"
