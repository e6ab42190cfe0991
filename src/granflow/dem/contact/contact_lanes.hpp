#pragma once
// The contact kernels of contact.hpp (geometry, Hertz, Mindlin, EPSD; PHYSICS.md §1) for
// several contacts at once, one per lane of a vector register: four with AVX2 (namespace
// lanes4), eight with AVX-512 (lanes8). A contact is one long chain of dependent square roots
// and divisions; several chains in one instruction stream overlap where the out-of-order core
// cannot overlap whole contacts. The laws are not copied here: contact_lanes.inc defines the
// lane number type and its Math (contact/number.hpp), and instantiates the same templates on
// it; a branch of the scalar kernel becomes a select of values both sides computed. So the
// results are bit for bit those of one contact at a time (tests/dem/test_contact_lanes.cpp);
// the build turns off FMA contraction (CMakeLists.txt), which the AVX-512 target would allow.
// Used only inside functions with the matching target attribute.
#include <immintrin.h>

#include "granflow/dem/contact/contact.hpp"
#include "granflow/dem/contact/lanes_available.hpp"
#include "granflow/dem/contact/rot_ops.hpp"

#if GRANFLOW_HAS_LANES

#define GRANFLOW_LANE_NAMESPACE lanes4
#define GRANFLOW_LANE_WIDTH 4
#define GRANFLOW_LANE_TARGET "avx2"
#include "granflow/dem/contact/contact_lanes.inc"
#undef GRANFLOW_LANE_NAMESPACE
#undef GRANFLOW_LANE_WIDTH
#undef GRANFLOW_LANE_TARGET

#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wpsabi"  // 64-byte vectors only inside avx512f functions
#define GRANFLOW_LANE_NAMESPACE lanes8
#define GRANFLOW_LANE_WIDTH 8
#define GRANFLOW_LANE_TARGET "avx512f,avx512dq"
#include "granflow/dem/contact/contact_lanes.inc"
#undef GRANFLOW_LANE_NAMESPACE
#undef GRANFLOW_LANE_WIDTH
#undef GRANFLOW_LANE_TARGET
#pragma GCC diagnostic pop
#endif
