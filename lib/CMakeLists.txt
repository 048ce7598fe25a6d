# One folder per layer (docs/architecture.md): core -> model -> {multibody, geometry, numerics, io}
# -> analyses. A layer includes only the layers before it (scripts/check-layers.sh).
add_library(hstool
  src/core/error.cpp
  src/model/json_reader.cpp
  src/model/model.cpp
  src/model/config.cpp
  src/model/urdf.cpp
  src/model/kinematics.cpp
  src/multibody/multibody.cpp
  src/geometry/geometry.cpp
  src/numerics/peaks.cpp
  src/numerics/second_order.cpp
  src/numerics/linear_segment.cpp
  src/io/output.cpp
  src/io/sweep.cpp
  src/io/sweep_runner.cpp
  src/io/svg.cpp
  src/analyses/contact.cpp
  src/analyses/limits/iso15066.cpp
  src/analyses/info/info.cpp
  src/analyses/impact/impact.cpp
  src/analyses/impact/options.cpp
  src/analyses/impact/masses.cpp
  src/analyses/impact/reduced.cpp
  src/analyses/impact/simulate.cpp
  src/analyses/impact/summary.cpp
  src/analyses/impact/writers.cpp
  src/analyses/speed_limit/speed_limit.cpp
  src/analyses/assess/options.cpp
  src/analyses/assess/points.cpp
  src/analyses/assess/assess.cpp
  src/analyses/assess/writers.cpp
  src/analyses/assess/report.cpp
  src/analyses/cover/options.cpp
  src/analyses/cover/cover.cpp
  src/analyses/cover/clearance.cpp
  src/analyses/cover/writers.cpp
  src/analyses/passive_select/passive_select.cpp
  src/analyses/passive_select/options.cpp
  src/analyses/passive_select/response.cpp
  src/analyses/passive_select/ranking.cpp
  src/analyses/passive_select/writers.cpp
  src/analyses/passive_select/sweep.cpp
  src/analyses/passive_select/writers_sweep.cpp
  src/analyses/passive_select/online.cpp
  src/analyses/passive_select/writers_online.cpp
  src/analyses/manipulability/manipulability.cpp
  src/analyses/manipulability/options.cpp
  src/analyses/manipulability/optimize.cpp
  src/analyses/manipulability/writers.cpp
  src/analyses/recovery/options.cpp
  src/analyses/recovery/reference.cpp
  src/analyses/recovery/recovery.cpp
  src/analyses/recovery/simulate.cpp
  src/analyses/recovery/writers.cpp
  src/analyses/admittance/admittance.cpp
  src/analyses/admittance/options.cpp
  src/analyses/admittance/simulate.cpp
  src/analyses/admittance/feedforward.cpp
  src/analyses/admittance/writers.cpp
  src/analyses/task_axes.cpp
  src/analyses/impedance/impedance.cpp
  src/analyses/impedance/controller.cpp
  src/analyses/impedance/simulate.cpp
  src/analyses/impedance/options.cpp
  src/analyses/impedance/writers.cpp
)
if(HSTOOL_UNITY)
  set_target_properties(hstool PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
  # CGAL stays in its one translation unit (docs/architecture.md)
  set_source_files_properties(src/geometry/geometry.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endif()
target_include_directories(hstool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_include_directories(hstool SYSTEM PRIVATE ${Simbody_INCLUDE_DIR})
target_link_libraries(hstool PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json PRIVATE ${Simbody_LIBRARIES} Threads::Threads CGAL::CGAL urdfdom::urdfdom_model)
target_compile_options(hstool PRIVATE ${HSTOOL_WARNINGS})
target_compile_definitions(hstool PUBLIC HSTOOL_VERSION="${PROJECT_VERSION}")
# GCC 12 reports -Warray-bounds inside SimTK::Rotation's inlined copy (a known false positive of
# that compiler on Simbody's Mat/Vec layout); only the Simbody translation units get the exception.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set_source_files_properties(src/multibody/multibody.cpp src/analyses/impact/masses.cpp src/analyses/impact/simulate.cpp PROPERTIES COMPILE_OPTIONS "-Wno-array-bounds")
endif()
