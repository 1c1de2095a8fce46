# rispa-web in a real browser: headless chromium through chromium-driver and python3-selenium, against rispad
# on the simulated rig in real time. Skipped (77) where they are missing. The screenshot goes to results/.
if(TARGET rispa-web)
  add_test(NAME "web:browser"
           COMMAND /usr/bin/python3 -B ${CMAKE_CURRENT_SOURCE_DIR}/browser_test.py $<TARGET_FILE:rispad>
                   $<TARGET_FILE:rispa-web> ${PROJECT_SOURCE_DIR}/results/live_view.png)
  # COST: 12-19 s, so that ctest -j starts it among the first (tests/long_tests.cmake).
  set_tests_properties("web:browser" PROPERTIES LABELS web SKIP_RETURN_CODE 77 TIMEOUT 180 COST 13)
endif()
if(TARGET rispa_web_core)
  rispa_add_test(NAME web_tests LABEL web SOURCES test_web_core.cpp LIBS rispa_web_core)
endif()
