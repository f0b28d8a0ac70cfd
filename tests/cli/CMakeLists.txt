if(TARGET dynkern_cli)
  dynkern_test(test_cli test_cli.cpp test_lowrank_cli.cpp test_real_data_cli.cpp test_sparse_lowrank_cli.cpp)
  add_dependencies(test_cli dynkern_cli)
  # test_real_data_cli.cpp runs scripts/real_data_study.sh and real_data_report.py.
  target_compile_definitions(test_cli PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dynkern_test(test_cli_simulate test_simulate.cpp)
  add_dependencies(test_cli_simulate dynkern_cli)
  target_compile_definitions(test_cli_simulate PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dynkern_test(test_cli_identify test_identify_cli.cpp)
  add_dependencies(test_cli_identify dynkern_cli)
  target_link_libraries(test_cli_identify PRIVATE nlohmann_json::nlohmann_json)
  # The CLI's child-process helper, compiled into the test (white box).
  dynkern_test(test_cli_process test_process.cpp ${PROJECT_SOURCE_DIR}/cli/process.cpp)
  target_include_directories(test_cli_process PRIVATE ${PROJECT_SOURCE_DIR}/cli)
  # The hostile-input suite (issue 18): one ctest test per table row.
  dynkern_test(test_cli_hostile test_hostile_cli.cpp)
  add_dependencies(test_cli_hostile dynkern_cli)
endif()
