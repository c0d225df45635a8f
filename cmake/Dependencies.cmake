# Every third-party dependency, all from Debian packages (scripts/install-deps). Nothing is
# downloaded at build time. Imported targets' include directories are SYSTEM includes, so their
# warnings do not trip -Werror on our targets.

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
find_package(assimp REQUIRED)
find_package(embree 3 REQUIRED)
find_package(mujoco REQUIRED)
find_package(Ceres REQUIRED)
find_package(NLopt REQUIRED)
find_package(fcl REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CCD REQUIRED IMPORTED_TARGET ccd)

# Debian 12: VTK (pulled in by PCL) references MPI::MPI_C; find it first or generation fails.
find_package(MPI COMPONENTS C REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common kdtree search filters sample_consensus segmentation
                                          features registration)

# Our own wrappers so the rest of the build names one target per dependency.
add_library(tactex_dep_opencv INTERFACE)
target_link_libraries(tactex_dep_opencv INTERFACE opencv_core opencv_imgproc opencv_imgcodecs)
add_library(tactex::dep::opencv ALIAS tactex_dep_opencv)

# PCL exports variables rather than one target; wrap them, with its includes marked SYSTEM.
add_library(tactex_dep_pcl INTERFACE)
target_include_directories(tactex_dep_pcl SYSTEM INTERFACE ${PCL_INCLUDE_DIRS})
# Only the components' own libraries: ${PCL_LIBRARIES} would also link all of VTK.
target_link_libraries(tactex_dep_pcl INTERFACE
  ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES} ${PCL_FILTERS_LIBRARIES}
  ${PCL_SAMPLE_CONSENSUS_LIBRARIES} ${PCL_SEGMENTATION_LIBRARIES} ${PCL_FEATURES_LIBRARIES}
  ${PCL_REGISTRATION_LIBRARIES})
target_compile_definitions(tactex_dep_pcl INTERFACE ${PCL_DEFINITIONS})
add_library(tactex::dep::pcl ALIAS tactex_dep_pcl)

if(TACTEX_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(TACTEX_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  # Optional, benchmarks only (libopen3d-dev): the ICP benchmark's Open3D case. Nothing else links it.
  find_package(Open3D QUIET)
  if(Open3D_FOUND)
    message(STATUS "Open3D ${Open3D_VERSION}: the ICP benchmark compares against it")
  else()
    message(STATUS "Open3D not found: the ICP benchmark runs without its Open3D case")
  endif()
endif()
