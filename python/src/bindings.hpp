#pragma once
// The pieces of the _granflow extension module, one file each.
#include <pybind11/pybind11.h>

namespace granflow::python {

void bind_case(pybind11::module_& m);
void bind_simulation(pybind11::module_& m);
void bind_studies(pybind11::module_& m);

}  // namespace granflow::python
