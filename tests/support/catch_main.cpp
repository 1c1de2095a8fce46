// Catch2's default main returns the number of failed assertions, and ctest treats exit code 4 as
// SKIPPED (tests/support/skip.hpp): a test with exactly four failures would be reported skipped.
// Every failure therefore exits 1; only skip_test() exits 4.
#define CATCH_CONFIG_RUNNER
#include <catch2/catch.hpp>

int main(int argc, char* argv[]) { return Catch::Session().run(argc, argv) == 0 ? 0 : 1; }
