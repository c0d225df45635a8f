# tactex::solvers — numerical building blocks: nearest neighbours, normals, ICP, the multi-view
# pose refinement (Ceres). Uses tactex::models types only.
file(GLOB SOLVERS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
tactex_library(solvers
  SOURCES ${SOLVERS_SOURCES}
  PUBLIC_DEPS tactex::models
  PRIVATE_DEPS NLopt::nlopt Ceres::ceres)  # constrained_minimize; multiview_refinement
