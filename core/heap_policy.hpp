// How freed memory goes back to the OS. glibc's defaults hand every freed
// block above a moving threshold, and a heap's free top past 128 KiB, back
// at once, so a training step that frees and reallocates the same
// activations each layer faults fresh, zeroed pages in again. Since the
// model library runs its attention slices on OpenMP's threads (their
// allocations land in glibc's per-thread arenas), an opt-125m float32 step
// at T = 1024 on the 2-core AMD EPYC VM took 150k page faults and a
// quarter of its CPU time in the kernel: 4.0 s a step against 2.1 s with
// the heap kept (bench_model --glibc-heap, docs/benchmarks.md). Peak memory
// is the same; only the return after the peak is given up.
#pragma once

namespace meshlm {

// Keeps blocks up to 32 MiB (glibc's ceiling for the mmap threshold) in the
// heap, and larger ones too where a thread's arena can hold them (no mmap
// count), never trims a heap's top below 2 GiB free, and pads its growth by
// 16 MiB. Leaves glibc alone where the environment sets its own malloc
// settings (MALLOC_*_ variables or glibc.malloc tunables). Call
// once at a process's entry, before the first large allocation. Returns
// whether the settings are in force.
bool keep_freed_memory_in_heap();

// Whether the environment sets glibc's malloc settings itself (MALLOC_*_
// variables or glibc.malloc tunables), which keep_freed_memory_in_heap leaves.
bool environment_sets_malloc();

}  // namespace meshlm
