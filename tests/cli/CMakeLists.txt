if(TARGET dynkern_cli)
  dynkern_test(test_cli test_cli.cpp test_lowrank_cli.cpp)
  add_dependencies(test_cli dynkern_cli)
endif()
