#pragma once
/// \file analysis.hpp
/// All of mrfluid's analysis: contact bonds and clusters, chain orientation and spanning
/// clusters, the virial stress split by contribution, scalar measures, the energy-ledger view
/// and the one-call snapshot analysis. Definitions: docs/analysis.md.

#include "mrfluid/analysis/chains.hpp"
#include "mrfluid/analysis/clusters.hpp"
#include "mrfluid/analysis/energy_ledger.hpp"
#include "mrfluid/analysis/measures.hpp"
#include "mrfluid/analysis/snapshot_analysis.hpp"
#include "mrfluid/analysis/stress.hpp"
