if(TARGET dynkern_cli)
  dynkern_test(test_cli test_cli.cpp test_lowrank_cli.cpp test_real_data_cli.cpp test_sparse_lowrank_cli.cpp)
  add_dependencies(test_cli dynkern_cli)
  # test_real_data_cli.cpp runs scripts/real_data_study.sh and real_data_report.py.
  target_compile_definitions(test_cli PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  dynkern_test(test_cli_simulate test_simulate.cpp)
  add_dependencies(test_cli_simulate dynkern_cli)
  target_compile_definitions(test_cli_simulate PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
