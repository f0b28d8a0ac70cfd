if(TARGET dynkern_cli)
  # The commands run as child processes, in one binary: test_real_data_cli.cpp
  # runs scripts/real_data_study.sh and real_data_report.py; test_hostile_cli.cpp
  # is the hostile-input suite (issue 18), one ctest test per table row.
  dynkern_test(test_cli test_cli.cpp test_general_cli.cpp test_lowrank_cli.cpp test_real_data_cli.cpp
               test_sparse_lowrank_cli.cpp test_simulate.cpp test_identify_cli.cpp test_hostile_cli.cpp)
  add_dependencies(test_cli dynkern_cli)
  target_compile_definitions(test_cli PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(test_cli PRIVATE nlohmann_json::nlohmann_json)
  # The CLI's child-process helper, compiled into the test (white box).
  dynkern_test(test_cli_process test_process.cpp ${PROJECT_SOURCE_DIR}/cli/process.cpp)
  target_include_directories(test_cli_process PRIVATE ${PROJECT_SOURCE_DIR}/cli)
endif()
