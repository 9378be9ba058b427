# tests of the validation layer: the Bullet world on hand-built robots and objects with known
# answers, dense trajectory re-checking, and agreement with the FCL world on the shipped scene.
decant_test(decant_validation_test
  SOURCES validation_world_test.cpp trajectory_check_test.cpp
  LIBS decant::validation decant::collision)
