# Read by ctest in each test folder after the tests discovered there (rispa_add_test keeps it last): the tests
# of long_tests.txt get their COST, so that `ctest -j` starts them first instead of ending a run on one of them
# with a core idle. ctest's own cost data cannot do this for our tests: it reads a test's name in
# CTestCostData.txt only up to the first space. A name that is not a test of the folder is passed over.
file(STRINGS "${CMAKE_CURRENT_LIST_DIR}/long_tests.txt" rispa_long_tests REGEX "^[0-9]")
foreach(rispa_line IN LISTS rispa_long_tests)
  string(REGEX MATCH "^([0-9.]+) (.+)$" rispa_matched "${rispa_line}")
  set_tests_properties("${CMAKE_MATCH_2}" PROPERTIES COST ${CMAKE_MATCH_1})
endforeach()
