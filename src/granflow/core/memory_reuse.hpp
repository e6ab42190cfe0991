#pragma once
// The allocator told to keep large freed blocks for reuse (glibc; elsewhere nothing happens).

namespace granflow {

/// Every output builds buffers of megabytes (the frame's text, the checkpoint's bytes). By
/// default glibc maps each such block afresh and unmaps it when freed, so every output pays a
/// page fault per 4 KiB again: in the 2D collapse about 20 ms of an output's 32 ms
/// (docs/performance.md, "What makes granflow fast"). Blocks below 32 MiB then come from the
/// heap, and up to 256 MiB of freed heap stays mapped, so the next output reuses the same
/// pages. Call once, at the start of main, before the first large allocation.
void reuse_freed_memory();

}  // namespace granflow
