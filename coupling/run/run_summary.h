#pragma once
// summary.json: what a run did and found, in SI (2D quantities per unit depth), written by
// rank 0 at the end of every run.

#include <filesystem>

#include "bed_builder.h"
#include "case_config.h"
#include "coupler.h"
#include "decomposition.h"
#include "irrigation.h"

namespace lbdem::coupling {

struct RunResult;

struct SummaryInputs {
  const CaseConfig& config;
  const lbm::Decomposition& decomposition;
  int threads;
  const Coupler& coupler;
  const Irrigation& irrigation;
  const PackingReport& packing;
};

void writeSummary(const std::filesystem::path& outDir, const SummaryInputs& in, const RunResult& r);

}  // namespace lbdem::coupling
