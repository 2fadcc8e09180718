#pragma once
// A global operator new that counts: link counting_allocator.cpp into a test executable and
// read the count around the code under test.

namespace steadyfeed::test {

// Number of calls to any global operator new so far in this process.
long allocation_count() noexcept;

}  // namespace steadyfeed::test
