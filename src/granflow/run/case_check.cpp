#include "granflow/run/case_check.hpp"

#include <cmath>

#include "granflow/cases/case_factory.hpp"

namespace granflow {

CaseCheck check_case(const Config& cfg, const std::string& packing_cache_dir,
                     std::ostream* progress) {
  const auto sim = make_simulation(cfg, packing_cache_dir, progress);
  CaseCheck c;
  c.particles = sim->particle_count();
  c.time_step = sim->time_step();
  c.end_time = cfg.real("case.end_time");
  c.steps = static_cast<std::int64_t>(std::ceil(c.end_time / c.time_step - 1e-9));
  c.output_interval = cfg.real("output.interval");
  c.derived = sim->derived_quantities();
  return c;
}

}  // namespace granflow
