#include "granflow/cases/parameter_table.hpp"

#include "granflow/cases/dem_case.hpp"
#include "granflow/cases/sph_case.hpp"
#include "granflow/config/common_parameters.hpp"

namespace granflow {

const ParameterTable& all_parameters() {
  static const ParameterTable table = [] {
    ParameterTable t = common_parameters();
    for (auto&& part : {dem_parameters(), sph_parameters()})
      t.insert(t.end(), part.begin(), part.end());
    return t;
  }();
  return table;
}

}  // namespace granflow
