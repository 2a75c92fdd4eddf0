# The report in a browser: headless Chromium driven over the DevTools protocol by a node script
# (puppeteer-core, installed by the test into this build folder, never into the sources).
# Skipped (77) when chromium, node or npm is missing or puppeteer-core cannot be installed.
add_test(NAME report.browser
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run-browser-test.sh $<TARGET_FILE:coplan>
                 ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(report.browser PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600 LABELS browser)
