# The example programs of docs/api.md, built like a user's program (public
# headers only, dynkern::dynkern) and run by the test suite.
add_executable(train_and_predict train_and_predict.cpp)
target_link_libraries(train_and_predict PRIVATE dynkern::dynkern dynkern_warnings dynkern_sanitize)
add_executable(robot_torques robot_torques.cpp)
target_link_libraries(robot_torques PRIVATE dynkern::dynkern dynkern_warnings dynkern_sanitize)

if(DYNKERN_BUILD_TESTS AND TARGET dynkern_cli)
  set(dir ${CMAKE_CURRENT_BINARY_DIR}/run)
  add_test(NAME example_data
           COMMAND ${CMAKE_COMMAND} -E env OMP_WAIT_POLICY=PASSIVE
                   $<TARGET_FILE:dynkern_cli> simulate --dof 3 --robot-seed 5 --seed 1 --samples 400 --friction
                   --normalize --noise 0.02 --robot-out ${dir}/robot.json --out ${dir}/train.csv)
  add_test(NAME example_test_data
           COMMAND ${CMAKE_COMMAND} -E env OMP_WAIT_POLICY=PASSIVE
                   $<TARGET_FILE:dynkern_cli> simulate --robot ${dir}/robot.json --seed 2 --samples 200 --friction
                   --normalize --out ${dir}/test.csv)
  add_test(NAME example_train_and_predict
           COMMAND ${CMAKE_COMMAND} -E env OMP_WAIT_POLICY=PASSIVE
                   $<TARGET_FILE:train_and_predict> ${dir}/train.csv ${dir}/test.csv ${dir}/model.dkm)
  set_tests_properties(example_data PROPERTIES FIXTURES_SETUP example_train)
  set_tests_properties(example_test_data PROPERTIES FIXTURES_SETUP example_test FIXTURES_REQUIRED example_train)
  set_tests_properties(example_train_and_predict PROPERTIES FIXTURES_REQUIRED "example_train;example_test"
                       LABELS example)
  # robot_torques on data simulated from the same URDF: exactly its torques.
  add_test(NAME example_robot_data
           COMMAND ${CMAKE_COMMAND} -E env OMP_WAIT_POLICY=PASSIVE
                   $<TARGET_FILE:dynkern_cli> simulate --robot ${PROJECT_SOURCE_DIR}/robots/panda.urdf --seed 3
                   --samples 300 --friction --out ${dir}/panda.csv)
  add_test(NAME example_robot_torques
           COMMAND $<TARGET_FILE:robot_torques> ${PROJECT_SOURCE_DIR}/robots/panda.urdf ${dir}/panda.csv --friction)
  set_tests_properties(example_robot_data PROPERTIES FIXTURES_SETUP example_panda)
  set_tests_properties(example_robot_torques PROPERTIES FIXTURES_REQUIRED example_panda LABELS example
                       PASS_REGULAR_EXPRESSION "joint 7: nMSE 0  correlation 1.000")
  file(MAKE_DIRECTORY ${dir})
endif()
