include(GoogleTest)

# Shared canonical fixtures: scenes, shapes, the data folder.
add_library(tactex_test_fixtures STATIC fixtures/fixtures.cpp)
target_include_directories(tactex_test_fixtures PUBLIC fixtures/include)
target_link_libraries(tactex_test_fixtures PUBLIC tactex::models GTest::gtest)
target_compile_definitions(tactex_test_fixtures PUBLIC
  TACTEX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
tactex_warnings(tactex_test_fixtures)

# One test program per module and label: <module>/*_test.cpp are "unit", *_data_test.cpp need
# TACTEX_DATA_DIR ("data"), *_slow_test.cpp take long ("slow"), *_slurm_test.cpp start a local Slurm
# ("slurm").
function(tactex_module_tests module)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  file(GLOB all CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_test.cpp)
  set(unit ${all})
  foreach(label data slow slurm)
    file(GLOB labelled CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/*_${label}_test.cpp)
    if(labelled)
      list(REMOVE_ITEM unit ${labelled})
      set(target tactex_${module}_${label}_tests)
      add_executable(${target} ${labelled})
      target_link_libraries(${target} PRIVATE ${ARG_LIBS} tactex_test_fixtures GTest::gtest_main)
      tactex_warnings(${target})
      gtest_discover_tests(${target} PROPERTIES LABELS "${label}" DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
  if(unit)
    set(target tactex_${module}_tests)
    add_executable(${target} ${unit})
    target_link_libraries(${target} PRIVATE ${ARG_LIBS} tactex_test_fixtures GTest::gtest_main)
    tactex_warnings(${target})
    gtest_discover_tests(${target} PROPERTIES LABELS "unit" DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

tactex_module_tests(models LIBS tactex::models)
tactex_module_tests(solvers LIBS tactex::solvers)
tactex_module_tests(sim LIBS tactex::sim)
tactex_module_tests(perception LIBS tactex::perception tactex::sim)  # sim only makes test data
tactex_module_tests(planning LIBS tactex::planning)
tactex_module_tests(experiments LIBS tactex::experiments tactex::sim)  # sim only provides the rock cycle's world
tactex_module_tests(apps LIBS tactex::models)
target_link_libraries(tactex_apps_tests PRIVATE nlohmann_json::nlohmann_json)
target_link_libraries(tactex_experiments_tests PRIVATE yaml-cpp)  # reads the experiment presets
# The refinement's residuals are internal to solvers (solvers/src): their Jacobian test sees them there.
target_include_directories(tactex_solvers_tests PRIVATE ${PROJECT_SOURCE_DIR}/solvers/src)
target_link_libraries(tactex_solvers_tests PRIVATE Ceres::ceres)
foreach(target tactex_apps_tests tactex_apps_data_tests tactex_apps_slurm_tests tactex_perception_data_tests)
  target_compile_definitions(${target} PRIVATE TACTEX_BINARY="$<TARGET_FILE:tactex>")
  add_dependencies(${target} tactex)
endforeach()

# Schema checks run the reference JSON-Schema validator (Debian's python3-jsonschema).
add_test(NAME schemas.validate_examples
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/schemas/validate_examples.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tactex>)
set_tests_properties(schemas.validate_examples PROPERTIES LABELS "unit")

# The figure notebooks run headless (Debian's nbclient, ipykernel, matplotlib) on a tiny experiment.
add_test(NAME notebooks.table_plane_figure
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/notebooks/figure_notebook_test.py
                 ${PROJECT_SOURCE_DIR} $<TARGET_FILE:tactex>)
set_tests_properties(notebooks.table_plane_figure PROPERTIES LABELS "unit")
