dynkern_test(test_experiment test_experiment.cpp)
if(TARGET dynkern_cli)
  add_dependencies(test_experiment dynkern_cli)
endif()
# The docs' report generator (scripts/results_report.py) runs on the command's output.
target_compile_definitions(test_experiment PRIVATE DYNKERN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
