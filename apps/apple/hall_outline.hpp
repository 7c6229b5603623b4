#pragma once
// A hall from above for the pictures of `apple eval plan` and `apple eval drive`.

#include "apple/plot/line_plot.hpp"
#include "apple/sim/scenario.hpp"

namespace apple::cli {

/// Outlines of the hall's walls, racks, columns and floor pallets as one series of closed
/// polylines (hall frame, m).
[[nodiscard]] plot::Series hall_outline(const sim::Scenario& scenario);

}  // namespace apple::cli
