# End-to-end tests of the mbemu command-line tool (they run the built binary).
mbemu_add_test(test_tools SOURCES test_trace_cli.cpp LIBS mbemu::model)
add_dependencies(test_tools mbemu)
target_compile_definitions(test_tools PRIVATE MBEMU_TOOL="$<TARGET_FILE:mbemu>")
