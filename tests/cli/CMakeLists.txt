# End-to-end tests of the dynkern command-line tool (run through $DYNKERN_CLI).
if(TARGET dynkern_cli)
  dynkern_test(test_cli_simulate test_simulate.cpp)
  add_dependencies(test_cli_simulate dynkern_cli)
endif()
