# End-to-end tests of the mbemu command-line tool (they run the built binary).
mbemu_add_test(test_tools SOURCES test_trace_cli.cpp test_plot_cli.cpp LIBS mbemu::model)
add_dependencies(test_tools mbemu)
target_compile_definitions(test_tools PRIVATE MBEMU_TOOL="$<TARGET_FILE:mbemu>")

# Sound Speed Manager (its own library, ../shared/tools/ssm) against the mbemud executable.
foreach(mode sis5 sis4)
  add_test(NAME ssm_${mode}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/ssm_check.sh ${mode} $<TARGET_FILE:mbemud>
      ${PROJECT_SOURCE_DIR}/../shared/tools/ssm
      ${PROJECT_SOURCE_DIR}/../shared/data/terrain/JD211_public_Release_1-4_UTM.bag)
  set_tests_properties(ssm_${mode} PROPERTIES SKIP_REGULAR_EXPRESSION "MBEMU-SKIPPED:" TIMEOUT 180
    LABELS slow)
endforeach()

# Independent readers (../shared/tools) on what mbemud and mbemu write (reader_check.sh):
# kmall.py on every .kmall, pyread7k on every .s7k, and MB-System on the three formats of one
# live run. Skipped (CTest SKIPPED) where ../shared is absent.
foreach(mode kmall s7k three)
  set(name_kmall interop_kmall_py)
  set(name_s7k interop_pyread7k)
  set(name_three interop_mbsystem_live)
  add_test(NAME ${name_${mode}}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/reader_check.sh ${mode} $<TARGET_FILE:mbemud>
      $<TARGET_FILE:mbemu> ${PROJECT_SOURCE_DIR}/../shared)
  set_tests_properties(${name_${mode}} PROPERTIES SKIP_REGULAR_EXPRESSION "MBEMU-SKIPPED:"
    TIMEOUT 400 LABELS "interop;slow")
endforeach()

# The installed copy and the .deb (install_check.sh, docs/install.md): cmake --install into a
# temporary prefix and the installed mbemud run on its installed configuration; cpack's .deb
# (control fields, file list); systemd-analyze verify on the unit. Nothing is installed system-wide.
foreach(mode prefix deb unit)
  add_test(NAME install_${mode}
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_check.sh ${mode} ${PROJECT_BINARY_DIR})
  set_tests_properties(install_${mode} PROPERTIES SKIP_REGULAR_EXPRESSION "MBEMU-SKIPPED:"
    TIMEOUT 300 LABELS install RESOURCE_LOCK mbemu_install_staging)
endforeach()
