# tactex::sim — the simulated world: Embree ray casting for the RGB-D sensor, MuJoCo contact physics.
# Uses tactex::models only; nothing above it may know it runs in simulation.
file(GLOB SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
tactex_library(sim
  SOURCES ${SIM_SOURCES}
  PUBLIC_DEPS tactex::models
  PRIVATE_DEPS embree mujoco::mujoco)
