# The mbemu command-line tool: one file per subcommand (cmd_<name>.cpp registers itself).
set(MBEMU_TOOL_SOURCES mbemu.cpp cli.cpp water_column_dump.cpp plot_water_column.cpp)
foreach(cmd trace bench decode convert simulate plot navgen replay s7k_client)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_${cmd}.cpp)
    list(APPEND MBEMU_TOOL_SOURCES cmd_${cmd}.cpp)
  endif()
endforeach()
add_executable(mbemu ${MBEMU_TOOL_SOURCES})
target_link_libraries(mbemu PRIVATE mbemu::model mbemu::core mbemu::geo mbemu::sim
  mbemu::protocols mbemu::drivers ZLIB::ZLIB mbemu_warnings mbemu_opt)
set_target_properties(mbemu PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
