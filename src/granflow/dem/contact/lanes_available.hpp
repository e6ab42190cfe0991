#pragma once
// Whether this compiler builds the lane kernels (contact_lanes.hpp). Clang refuses vector
// arguments wider than the default target in the laws' templates, which carry no target of
// their own (GCC warns only, and inlines them into the kernels with the target): a clang build
// (the sanitizer build) runs the one-contact loop only.
#if defined(__clang__)
#define GRANFLOW_HAS_LANES 0
#else
#define GRANFLOW_HAS_LANES 1
#endif
