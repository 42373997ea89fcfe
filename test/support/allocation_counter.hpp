// Counts heap allocations in a test executable, for the "no allocation after
// construction" tests. Referencing allocation_count() links
// allocation_counter.cpp, which replaces every form of global operator
// new/delete (paired malloc/free, so sanitizers stay quiet).
#pragma once

namespace quadtrack::test {

// Allocations (any operator new) since the program started.
long allocation_count();

// Allocations by the calling thread only: for code whose other threads (a
// writer thread, say) may allocate while the thread under test must not.
long thread_allocation_count();

}  // namespace quadtrack::test
