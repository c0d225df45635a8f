# tactex::models — plain data types, file formats and geometry. No simulation, no PCL.
file(GLOB MODELS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
tactex_library(models
  SOURCES ${MODELS_SOURCES}
  PUBLIC_DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp tactex::dep::opencv assimp::assimp nlohmann_json::nlohmann_json)
