#pragma once
#include "granflow/config/parameter.hpp"

namespace granflow {
/// Keys shared by both methods: [case], [column], [drum], [material], [output], [analysis].
ParameterTable common_parameters();
}  // namespace granflow
