// Counting malloc for the no-allocation tests: the binary replaces malloc & co. (glibc's __libc_*
// functions do the work) and counts the calls made while a CountingScope is open.
#pragma once

namespace dhosmc::test {

long allocations();
void start_counting();
void stop_counting();

struct CountingScope {
  CountingScope() { start_counting(); }
  ~CountingScope() { stop_counting(); }
  long count() const { return allocations(); }
};

}  // namespace dhosmc::test
