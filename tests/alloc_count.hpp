// Counts heap allocations (operator new and malloc/calloc/realloc) made while a function runs,
// to prove that a time loop allocates nothing. Not available under AddressSanitizer, which owns
// malloc: there `allocations_during` returns -1 and the tests that use it skip.
#pragma once

#include <functional>

namespace sltune::test {

/// Heap allocations made by `f` (on any thread), or -1 when they cannot be counted.
long allocations_during(const std::function<void()>& f);

}  // namespace sltune::test
