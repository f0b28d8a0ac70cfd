# libFuzzer targets (configure with Clang and -DDYNKERN_FUZZ=ON; the library
# is then built with coverage, AddressSanitizer and UBSan). Run by
# scripts/run-tests.sh for a bounded time on the kept seed corpora:
#   build-fuzz/tests/fuzz/fuzz_model -max_total_time=25 new/ tests/fuzz/corpus/model
# The robot JSON reader is in the robot layer; the other readers in the core.
set(fuzz_model_layer dynkern::core)
set(fuzz_csv_layer dynkern::core)
set(fuzz_robot_layer dynkern::robot)
foreach(target fuzz_model fuzz_csv fuzz_robot)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE ${${target}_layer} dynkern_warnings dynkern_sanitize)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  target_compile_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach()
