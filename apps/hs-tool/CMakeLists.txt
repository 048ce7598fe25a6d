add_executable(hs-tool
  main.cpp
  common.cpp
  cmd_info.cpp
  cmd_validate.cpp
  cmd_impact.cpp
  cmd_speed_limit.cpp
  cmd_assess.cpp
  cmd_limits.cpp
  cmd_cover_thickness.cpp
  cmd_passive_select.cpp
  cmd_manipulability.cpp
  cmd_recovery_plan.cpp
  cmd_admittance.cpp
  cmd_impedance.cpp
  cmd_import_urdf.cpp
)
target_link_libraries(hs-tool PRIVATE hstool CLI11::CLI11)
target_compile_options(hs-tool PRIVATE ${HSTOOL_WARNINGS})
install(TARGETS hs-tool RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
