dynkern_test(test_experiment test_experiment.cpp)
if(TARGET dynkern_cli)
  add_dependencies(test_experiment dynkern_cli)
endif()
