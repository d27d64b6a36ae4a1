#pragma once
/// \file io.hpp
/// All of mrfluid's file output: CSV time series (and the paper's columns), extended XYZ and VTK
/// snapshots, run manifests, checkpoints, and the file helpers they share. Formats:
/// docs/output_formats.md.

#include "mrfluid/io/checkpoint.hpp"
#include "mrfluid/io/csv.hpp"
#include "mrfluid/io/files.hpp"
#include "mrfluid/io/manifest.hpp"
#include "mrfluid/io/number_format.hpp"
#include "mrfluid/io/timeseries.hpp"
#include "mrfluid/io/version.hpp"
#include "mrfluid/io/vtk.hpp"
#include "mrfluid/io/xyz.hpp"
