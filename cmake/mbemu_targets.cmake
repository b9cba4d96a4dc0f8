# Interface targets every mbemu target links: warnings, optimisation, sanitizers.
add_library(mbemu_warnings INTERFACE)
target_compile_options(mbemu_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
  -Wimplicit-fallthrough
  # GCC 12 reports false -Wrestrict/-Wstringop-overflow positives inside libstdc++ at -O3.
  $<$<CXX_COMPILER_ID:GNU>:-Wno-restrict -Wno-stringop-overflow>)
if(MBEMU_WERROR)
  target_compile_options(mbemu_warnings INTERFACE -Werror)
endif()

add_library(mbemu_opt INTERFACE)
target_compile_options(mbemu_opt INTERFACE $<$<CONFIG:Release,RelWithDebInfo>:-O3 -fno-math-errno>)
if(MBEMU_NATIVE)
  target_compile_options(mbemu_opt INTERFACE -march=native)
endif()
if(MBEMU_SANITIZE)
  target_compile_options(mbemu_opt INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(mbemu_opt INTERFACE -fsanitize=address,undefined)
endif()
if(MBEMU_FUZZ)
  # libFuzzer (tools/fuzz.sh): every library instrumented for coverage, ASan and UBSan; the fuzz
  # executables add -fsanitize=fuzzer (fuzz/CMakeLists.txt). UBSan findings abort, so the fuzzer
  # keeps their inputs.
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "MBEMU_FUZZ needs clang: -DCMAKE_CXX_COMPILER=clang++")
  endif()
  target_compile_options(mbemu_opt INTERFACE -fsanitize=fuzzer-no-link,address,undefined -g
    -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(mbemu_opt INTERFACE -fsanitize=address,undefined)
endif()

# mbemu_library(NAME folder SOURCES ... DEPS ...): one static library mbemu::NAME.
function(mbemu_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  if(NOT ARG_SOURCES)
    # A folder whose sources have not landed yet: header-only for now.
    add_library(mbemu_${name} INTERFACE)
    add_library(mbemu::${name} ALIAS mbemu_${name})
    target_include_directories(mbemu_${name} INTERFACE ${PROJECT_SOURCE_DIR})
    target_link_libraries(mbemu_${name} INTERFACE ${ARG_PUBLIC_DEPS} mbemu_opt)
    return()
  endif()
  add_library(mbemu_${name} STATIC ${ARG_SOURCES})
  add_library(mbemu::${name} ALIAS mbemu_${name})
  target_include_directories(mbemu_${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(mbemu_${name} PUBLIC ${ARG_PUBLIC_DEPS} mbemu_opt
    PRIVATE ${ARG_PRIVATE_DEPS} mbemu_warnings)
endfunction()
