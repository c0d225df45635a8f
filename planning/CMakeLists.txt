# tactex::planning — where to push an object next (thesis Ch. 4): its footprint on the support plane,
# the potential over its configurations (x, y, theta), the planners and the push geometry. Works in
# the support plane's frame from points and models; it never asks the simulator.
file(GLOB PLANNING_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
tactex_library(planning
  SOURCES ${PLANNING_SOURCES}
  PUBLIC_DEPS tactex::models tactex::solvers
  PRIVATE_DEPS tactex::dep::opencv  # Delaunay (Subdiv2D), rasterisation, distance transform
               fcl PkgConfig::CCD  # exact collision checks (GJK / EPA)
               NLopt::nlopt)       # the continuous planner
