# Speed targets live here, never in timed unit tests.
add_executable(tactex_bench_sensor bench_sensor.cpp)
target_link_libraries(tactex_bench_sensor PRIVATE tactex::sim tactex_test_fixtures benchmark::benchmark)
tactex_warnings(tactex_bench_sensor)

add_executable(tactex_bench_physics bench_physics.cpp)
target_link_libraries(tactex_bench_physics PRIVATE tactex::sim tactex_test_fixtures benchmark::benchmark)
tactex_warnings(tactex_bench_physics)

add_executable(tactex_bench_perception bench_perception.cpp)
target_link_libraries(tactex_bench_perception PRIVATE tactex::perception tactex::sim tactex_test_fixtures benchmark::benchmark)
tactex_warnings(tactex_bench_perception)

# ICP against PCL and (optional) Open3D on the Stanford bunny; reads tests/solvers/stanford_bunny.hpp.
add_executable(tactex_bench_icp bench_icp.cpp)
target_include_directories(tactex_bench_icp PRIVATE ${PROJECT_SOURCE_DIR}/tests/solvers)
target_link_libraries(tactex_bench_icp PRIVATE tactex::solvers tactex::dep::pcl tactex_test_fixtures benchmark::benchmark)
if(Open3D_FOUND)
  target_link_libraries(tactex_bench_icp PRIVATE Open3D::Open3D)
  target_compile_definitions(tactex_bench_icp PRIVATE TACTEX_BENCH_OPEN3D)
endif()
tactex_warnings(tactex_bench_icp)

add_executable(tactex_bench_tracking bench_tracking.cpp)
target_link_libraries(tactex_bench_tracking PRIVATE tactex::perception tactex::sim tactex_test_fixtures benchmark::benchmark)
tactex_warnings(tactex_bench_tracking)

# Planning one push on the default scene; reads tests/planning/problems.hpp.
add_executable(tactex_bench_planning bench_planning.cpp)
target_include_directories(tactex_bench_planning PRIVATE ${PROJECT_SOURCE_DIR}/tests/planning)
target_link_libraries(tactex_bench_planning PRIVATE tactex::planning tactex_test_fixtures benchmark::benchmark)
tactex_warnings(tactex_bench_planning)

# The rock paper's perception: superquadric fits (both error functions) and features + selection + contours.
add_executable(tactex_bench_rocks bench_rocks.cpp)
target_link_libraries(tactex_bench_rocks PRIVATE tactex::experiments tactex::sim tactex_test_fixtures benchmark::benchmark)
tactex_warnings(tactex_bench_rocks)
