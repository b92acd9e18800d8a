// glibc gives each allocation above its mmap threshold (128 KB at first,
// raised as such blocks are freed) pages of its own and hands them back to
// the OS on free, and trims the heap's top past 128 KB free; the next
// step's tensors of the same sizes then fault every page in again, zeroed
// by the kernel. On the VMs this project runs on, a page fault is dear:
// kernel time (clearing and mapping pages) was 42% of opt-125m's float32
// training step, and keeping freed memory in the process made tiny's step
// 1.6x faster (docs/benchmarks.md). The price: the process keeps the
// memory of its peak until it exits, which a training run reaches every
// step anyway.
#pragma once

namespace meshlm {

// Blocks up to glibc's largest mmap threshold (32 MB) come from the heap,
// and the heap's free top is kept. Leaves glibc as it is where
// MALLOC_MMAP_THRESHOLD_ or MALLOC_TRIM_THRESHOLD_ is set (the user chose).
// Once per process, before the work; true when applied.
bool keep_freed_memory();

}  // namespace meshlm
