# The `tactex` command: one small executable with subcommands.

# The default scene is embedded so `tactex demo` runs from any folder.
set(EMBEDDED_SCENE ${PROJECT_SOURCE_DIR}/configs/scenes/tabletop.yaml)
set(EMBEDDED_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_scene.cpp)
add_custom_command(
  OUTPUT ${EMBEDDED_CPP}
  COMMAND ${CMAKE_COMMAND} -DINPUT=${EMBEDDED_SCENE} -DOUTPUT=${EMBEDDED_CPP}
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  DEPENDS ${EMBEDDED_SCENE} ${PROJECT_SOURCE_DIR}/cmake/EmbedText.cmake
  COMMENT "Embedding the default scene")

add_executable(tactex main.cpp render_job.cpp ${EMBEDDED_CPP})
target_include_directories(tactex PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(tactex PRIVATE tactex::sim CLI11::CLI11)
tactex_warnings(tactex)
