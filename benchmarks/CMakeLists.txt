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
