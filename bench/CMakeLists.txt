# Google Benchmark kernels (configure with -DHSTOOL_BUILD_BENCH=ON; see docs/performance.md).
find_package(benchmark REQUIRED)
add_executable(bench_kernels bench_kernels.cpp)
target_link_libraries(bench_kernels PRIVATE hstool benchmark::benchmark)
target_compile_options(bench_kernels PRIVATE ${HSTOOL_WARNINGS})
target_compile_definitions(bench_kernels PRIVATE HSTOOL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
