# Coverage-guided fuzz targets, one per decoder or parser of wire and file input (docs/reliability.md,
# "Fuzzing"). Each target (targets/<name>.cpp) defines LLVMFuzzerTestOneInput and is built
#  - with -DMBEMU_FUZZ=ON (clang, tools/fuzz.sh): as libFuzzer executable fuzz_<name>, with ASan and
#    UBSan, every mbemu library instrumented for coverage (cmake/mbemu_targets.cmake);
#  - in the normal build: as fuzz_replay_<name>, the target with replay_main.cpp, registered with
#    CTest (label fuzz) to replay corpus/<name>/ and regressions/<name>/ (kept crash inputs).

# mbemu_fuzz_target(NAME [SOURCES ...] LIBS ...): SOURCES are the parser's own files, compiled in
# where its library would bring in far more than the parser needs (the daemon, the ray engine).
function(mbemu_fuzz_target name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(src ${CMAKE_CURRENT_SOURCE_DIR}/targets/${name}.cpp ${ARG_SOURCES})
  if(MBEMU_FUZZ)
    add_executable(fuzz_${name} ${src})
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
    set(exe fuzz_${name})
  else()
    add_executable(fuzz_replay_${name} ${src} ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
    set(exe fuzz_replay_${name})
    set(dirs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name})
    if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
      list(APPEND dirs ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
    endif()
    add_test(NAME fuzz_replay_${name} COMMAND fuzz_replay_${name} ${dirs})
    set_tests_properties(fuzz_replay_${name} PROPERTIES LABELS fuzz)
  endif()
  target_link_libraries(${exe} PRIVATE ${ARG_LIBS} mbemu_warnings mbemu_opt)
  target_include_directories(${exe} PRIVATE ${PROJECT_SOURCE_DIR})
endfunction()

mbemu_fuzz_target(kmall LIBS mbemu::protocols)
mbemu_fuzz_target(all LIBS mbemu::protocols)
mbemu_fuzz_target(s7k LIBS mbemu::protocols)
mbemu_fuzz_target(s7k_frames LIBS mbemu::protocols)
mbemu_fuzz_target(nav_lexer LIBS mbemu::drivers)
mbemu_fuzz_target(nmea_sentence LIBS mbemu::drivers)
mbemu_fuzz_target(attitude_binary LIBS mbemu::drivers)
mbemu_fuzz_target(nav_decoder LIBS mbemu::drivers)
# config.cpp needs yaml-cpp, the model and the sim's section readers (water_column:);
# control.cpp, svp_file.cpp, svp_layers.cpp the model.
mbemu_fuzz_target(config_yaml SOURCES ${PROJECT_SOURCE_DIR}/src/daemon/config.cpp
  LIBS mbemu::sim mbemu::model yaml-cpp)
mbemu_fuzz_target(svp_file
  SOURCES ${PROJECT_SOURCE_DIR}/src/geo/svp_file.cpp ${PROJECT_SOURCE_DIR}/src/core/svp_layers.cpp
  LIBS mbemu::model)
mbemu_fuzz_target(modbus_pdu SOURCES ${PROJECT_SOURCE_DIR}/src/daemon/control.cpp
  LIBS mbemu::sim mbemu::model)  # its headers reach the sim's water-column types

# A replay with nothing to replay fails (it would check nothing): a missing corpus folder.
if(NOT MBEMU_FUZZ)
  add_test(NAME fuzz_replay_fails_without_inputs
    COMMAND fuzz_replay_modbus_pdu ${CMAKE_CURRENT_BINARY_DIR}/no-such-corpus)
  set_tests_properties(fuzz_replay_fails_without_inputs PROPERTIES LABELS fuzz WILL_FAIL TRUE)
endif()
