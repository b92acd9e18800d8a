// How freed memory goes back to the OS. glibc's defaults hand every freed
// block above a moving threshold (and the heap's free top) back at once, so
// a training step that frees and reallocates the same activations each
// layer faults fresh, zeroed pages in again: on the 2-core AMD EPYC VM an
// opt-125m step at T = 1024 took 150k page faults and a quarter of its CPU
// time in the kernel (clear_page), 3.1-3.2 s a step against 2.0-2.2 s with
// the heap kept (bench_model, docs/benchmarks.md). Peak memory is the same;
// only the return after the peak is given up.
#pragma once

namespace meshlm {

// Keeps blocks up to 32 MiB (glibc's ceiling for the mmap threshold) in the
// heap and never trims its top below 2 GiB of free space. Idempotent; call
// once at a process's entry, before the first large allocation.
void keep_freed_memory_in_heap();

}  // namespace meshlm
