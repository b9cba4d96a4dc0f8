#pragma once
// A test that cannot run here (a tool, a data file, a kernel feature is missing) says so with
// MBEMU_SKIP and returns: CTest reports it SKIPPED, not PASSED. The marker line goes to stdout,
// where tests/CMakeLists.txt's SKIP_REGULAR_EXPRESSION finds it; Catch2's WARN repeats the reason
// in the test's own report. Use only at the top level of a TEST_CASE body (it returns).

#include <iostream>

#include <catch2/catch.hpp>

/// The marker CTest matches (tests/CMakeLists.txt); keep both in step.
#define MBEMU_SKIP_MARKER "MBEMU-SKIPPED:"

/// Skips the current test case with a reason (stream expression), e.g.
/// MBEMU_SKIP("socat is not installed").
#define MBEMU_SKIP(reason_expr)                                               \
  do {                                                                        \
    std::cout << MBEMU_SKIP_MARKER " " << reason_expr << std::endl;           \
    WARN("skipped: " << reason_expr);                                         \
    return;                                                                   \
  } while (false)
