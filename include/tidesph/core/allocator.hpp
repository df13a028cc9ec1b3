#pragma once
// Every force evaluation allocates and frees arrays of N entries (slots, lists, exchange
// buffers). glibc returns freed memory at the top of the heap to the system once it passes its
// trim threshold (128 KiB, raised by its own heuristics), so the next evaluation takes the same
// pages back one fault at a time: measured on evrard at 10^4 with individual time steps (190
// evaluations, most over few particles), 12 % of the run in the kernel's page-fault path and
// 5 % in memset of fresh pages. keep_freed_memory() keeps up to 1 GiB of freed memory in the
// process and serves blocks up to 32 MiB from the heap: a freed block is reused, not added to,
// so the peak resident size grows little (457 against 437 bytes per particle at 10^6,
// docs/scaling.md); only the return of memory to the system is deferred.
namespace tidesph {
void keep_freed_memory();

// Hands what is freed and kept back to the system once (the set-up's initial conditions, which
// every rank draws whole, before the run's own memory is counted or needed).
void release_freed_memory();
}  // namespace tidesph
