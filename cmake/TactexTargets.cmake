# Helpers that give every tactex target the same warnings and layout.

function(tactex_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wconversion -Wno-sign-conversion)
  if(TACTEX_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# tactex_library(NAME SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# Creates tactex_<NAME> with alias tactex::<NAME>; public headers live in <folder>/include.
function(tactex_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(tactex_${name} ${ARG_SOURCES})
  add_library(tactex::${name} ALIAS tactex_${name})
  target_include_directories(tactex_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_link_libraries(tactex_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  set_target_properties(tactex_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  tactex_warnings(tactex_${name})
endfunction()
