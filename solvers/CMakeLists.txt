# tactex::solvers — numerical building blocks: nearest neighbours, normals, ICP (and, with the
# refinement issue, the Ceres problems). Uses tactex::models types only.
file(GLOB SOLVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
tactex_library(solvers
  SOURCES ${SOLVERS_SOURCES}
  PUBLIC_DEPS tactex::models
  PRIVATE_DEPS NLopt::nlopt)  # constrained_minimize
