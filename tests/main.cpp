// The test program's main: Catch2's, and under AddressSanitizer the leak check made here.
//
// Why here: LeakSanitizer checks at exit, after the libraries' static destructors have begun to
// stop their worker threads (OpenImageIO's pool, TBB's). A thread caught halfway through its
// exit crashes LSan's tracer ("Tracer caught signal 11", google/sanitizers#1353) after every
// test passed. Checked at the end of main, those threads are asleep; the exit check is then
// skipped, as LSan documents for __lsan_do_leak_check.

#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/lsan_interface.h>
#endif

int main(int argc, char** argv) {
  const int failures = Catch::Session().run(argc, argv);
#if defined(__SANITIZE_ADDRESS__)
  __lsan_do_leak_check();
#endif
  return failures;
}
