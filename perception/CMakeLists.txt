# tactex::perception — what the camera's frames say: reliable pixels, the support plane, objects.
# Works on any capture, simulated or real: it uses tactex::models (and solvers) only, never sim.
file(GLOB PERCEPTION_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
tactex_library(perception
  SOURCES ${PERCEPTION_SOURCES}
  PUBLIC_DEPS tactex::models tactex::solvers
  PRIVATE_DEPS tactex::dep::opencv tactex::dep::pcl)  # GrabCut; FPFH and RANSAC of scan_registration
# GCC 12 reports a false -Warray-bounds inside PCL's SVD transformation estimation (Eigen packet
# loads of a Vector3f, inlined into SampleConsensusPrerejective): not our code, only this file.
set_source_files_properties(src/scan_registration.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
