add_library(hstool
  src/error.cpp
  src/json_reader.cpp
  src/model.cpp
  src/config.cpp
  src/multibody.cpp
  src/output.cpp
  src/info.cpp
  src/contact.cpp
  src/impact.cpp
  src/sweep.cpp
  src/recovery.cpp
  src/admittance.cpp
  src/impedance.cpp
  src/iso15066.cpp
  src/speed_limit.cpp
  src/geometry.cpp
  src/cover.cpp
  src/passive_select.cpp
  src/manipulability.cpp
)
target_include_directories(hstool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_include_directories(hstool SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(hstool PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE ${Simbody_LIBRARIES} Threads::Threads CGAL::CGAL)
target_compile_options(hstool PRIVATE ${HSTOOL_WARNINGS})
target_compile_definitions(hstool PUBLIC HSTOOL_VERSION="${PROJECT_VERSION}")
# GCC 12 reports -Warray-bounds inside SimTK::Rotation's inlined copy (a known false positive of
# that compiler on Simbody's Mat/Vec layout); only the Simbody translation units get the exception.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/multibody.cpp src/impact.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
endif()
