#pragma once
// `granflow check`: what a validated case will run, before it runs (the command line prints it,
// the Python module returns it as a dict).
#include <cstddef>
#include <cstdint>
#include <ostream>
#include <string>
#include <vector>

#include "granflow/config/config.hpp"
#include "granflow/core/simulation.hpp"

namespace granflow {

struct CaseCheck {
  std::size_t particles = 0;
  double time_step = 0.0;  // s
  double end_time = 0.0;   // s
  std::int64_t steps = 0;  // steps to the end time
  double output_interval = 0.0;
  std::vector<Quantity> derived;  // the method's derived quantities (masses, Δt vs limits, ...)
};

/// Builds cfg's simulation (packing a DEM bed into the cache if it is not there yet) and reads
/// what it will run; a packing shows its progress on `progress` if given. Throws InputError for
/// a case that fails a check across keys.
CaseCheck check_case(const Config& cfg, const std::string& packing_cache_dir,
                     std::ostream* progress = nullptr);

}  // namespace granflow
