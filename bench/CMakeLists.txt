# Google Benchmark kernels (configure with -DHSTOOL_BUILD_BENCH=ON; see docs/performance.md).
find_package(benchmark REQUIRED)
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE hstool benchmark::benchmark)
target_compile_options(bench_kernels PRIVATE ${HSTOOL_WARNINGS})
target_compile_definitions(bench_kernels PRIVATE HSTOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Orocos KDL (issue 22): a bench-only reference for the manipulability core (BM_ManipulabilityCoreKdl).
find_package(orocos_kdl REQUIRED)
find_path(HSTOOL_KDL_INCLUDE_DIR kdl/tree.hpp REQUIRED)
target_include_directories(bench_kernels SYSTEM PRIVATE ${HSTOOL_KDL_INCLUDE_DIR} ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(bench_kernels PRIVATE ${orocos_kdl_LIBRARIES})
