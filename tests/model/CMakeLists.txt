rispa_add_test(NAME model_tests LABEL unit
  SOURCES test_hcs_dynamics.cpp
  LIBS rispa::model)
