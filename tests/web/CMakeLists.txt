mbemu_add_test(test_web
  SOURCES
    test_web_guard.cpp
    test_web_server.cpp
  LIBS mbemu::web mbemu::daemon)

# Browser tests: Debian's chromium driven by puppeteer-core (pinned in package.json and
# package-lock.json, installed into the build tree by `npm ci`); they run mbemud on the demo
# terrain with the web console on a free port. Skipped (MBEMU-SKIPPED) without chromium or npm.
add_test(NAME web_browser
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.sh $<TARGET_FILE:mbemud>
    ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(web_browser PROPERTIES SKIP_REGULAR_EXPRESSION "MBEMU-SKIPPED:" TIMEOUT 300)
