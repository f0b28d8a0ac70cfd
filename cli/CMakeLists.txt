# The dynkern command-line tool: a thin layer over the library, one file per command.
file(GLOB _cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(dynkern_cli ${_cli_sources})
set_target_properties(dynkern_cli PROPERTIES OUTPUT_NAME dynkern)
target_link_libraries(dynkern_cli PRIVATE dynkern::dynkern CLI11::CLI11 dynkern_warnings dynkern_arch dynkern_sanitize)
target_include_directories(dynkern_cli PRIVATE ${PROJECT_SOURCE_DIR}/cli ${CMAKE_CURRENT_BINARY_DIR}/generated)

# Plotting scripts run by the commands are embedded in the binary, so the tool
# works from any directory and after installation.
foreach(script plot_experiment plot_rank_study)
  set(_out ${CMAKE_CURRENT_BINARY_DIR}/generated/embedded_${script}.hpp)
  add_custom_command(OUTPUT ${_out}
    COMMAND ${CMAKE_COMMAND} -DINPUT=${PROJECT_SOURCE_DIR}/scripts/${script}.py -DOUTPUT=${_out} -DNAME=${script}
            -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    DEPENDS ${PROJECT_SOURCE_DIR}/scripts/${script}.py ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
    COMMENT "Embedding scripts/${script}.py")
  target_sources(dynkern_cli PRIVATE ${_out})
endforeach()
install(TARGETS dynkern_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
