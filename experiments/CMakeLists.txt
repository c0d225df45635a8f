# tactex::experiments — the exploration loop over the sensor and manipulator interfaces, its
# configuration, outputs and scores; later the experiment runner. Uses perception and planning
# (and models); never the simulator.
file(GLOB EXPERIMENTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
tactex_library(experiments
  SOURCES ${EXPERIMENTS_SOURCES}
  PUBLIC_DEPS tactex::perception tactex::planning
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json tactex::dep::opencv)
