#pragma once
#include "granflow/config/parameter.hpp"

namespace granflow {
/// Every key granflow knows: the shared keys, then [dem] and [sph]. Built once.
const ParameterTable& all_parameters();
}  // namespace granflow
