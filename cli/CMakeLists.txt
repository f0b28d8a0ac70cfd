# The dynkern command-line tool: a thin layer over the library, one file per command.
file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dynkern_cli ${_cli_sources})
set_target_properties(dynkern_cli PROPERTIES OUTPUT_NAME dynkern)
target_link_libraries(dynkern_cli PRIVATE dynkern::dynkern CLI11::CLI11 dynkern_warnings dynkern_arch dynkern_sanitize)
target_include_directories(dynkern_cli PRIVATE ${PROJECT_SOURCE_DIR}/cli)
install(TARGETS dynkern_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
