#pragma once
// mbemu plot --water-column FILE --ping N --out DIR: one fan of a water-column file drawn as a
// fan (across-track x depth, each beam's samples along its angle, dB colour scale, the bottom
// detections marked) and the stacked along-track echogram of the beam nearest the vertical of
// every fan in the file (ping x range). FILE: the water-column dump of `mbemu simulate
// --water-column` (tools/water_column_dump.hpp). --format svg (default: axes, labels and a colour
// bar over the raster) or png (the raster and a colour bar only).

#include "tools/cli.hpp"

namespace mbemu::tools {

/// Runs the water-column plot for `mbemu plot` (options: water-column, ping, out, format,
/// db-range). Returns the exit status; throws UsageError for bad options.
int plot_water_column(const Args& args);

}  // namespace mbemu::tools
