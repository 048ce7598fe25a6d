# Issue 22, parse once per sweep: a sweep whose keys all lie in the impact block reads the scenario
# and robot once and only the impact block per point; HSTOOL_SWEEP_FULL_PARSE=1 forces the path that
# loads the whole scenario per point (the path of every sweep before). Both must give the same bytes:
# rows (CSV and JSON, any --jobs), warnings, errors (naming the file, JSON path and sweep point) and
# exit codes. A robot.* key takes the full path; its rows must equal the fast path's. --points lists
# the same scenarios as a grid: the same rows.
# Given HSTOOL, WORKDIR, SCRATCH.
set(S ${WORKDIR}/configs/scenarios/seed000-link3-hybrid.json)

function(run_hs out_var err_var rc_var full)
  if(full)
    set(envs HSTOOL_SWEEP_FULL_PARSE=1)
  else()
    set(envs HSTOOL_SWEEP_FULL_PARSE=0)
  endif()
  execute_process(COMMAND ${CMAKE_COMMAND} -E env ${envs} ${HSTOOL} ${ARGN} WORKING_DIRECTORY ${WORKDIR}
                  OUTPUT_VARIABLE o ERROR_VARIABLE e RESULT_VARIABLE r)
  set(${out_var} "${o}" PARENT_SCOPE)
  set(${err_var} "${e}" PARENT_SCOPE)
  set(${rc_var} "${r}" PARENT_SCOPE)
endfunction()

# The same command on both paths: identical stdout, stderr and exit code; expected exit `want`.
function(same_both name want)
  run_hs(o1 e1 r1 FALSE ${ARGN})
  run_hs(o2 e2 r2 TRUE ${ARGN})
  if(NOT r1 EQUAL want)
    message(FATAL_ERROR "${name}: exit ${r1}, expected ${want}: ${e1}")
  endif()
  if(NOT r1 EQUAL r2 OR NOT o1 STREQUAL o2 OR NOT e1 STREQUAL e2)
    message(FATAL_ERROR "${name}: parse-once and full parse differ (exit ${r1} vs ${r2})\n--- stderr\n${e1}\n--- full\n${e2}")
  endif()
  string(LENGTH "${o1}" n)
  message(STATUS "${name}: same bytes (${n} of stdout), exit ${r1}")
endfunction()

set(GRID --sweep impact.strategy=hybrid,instant,rigid --sweep impact.human.mass=40,75.5 --sweep impact.human.speed=0.2,0.45
         --sweep impact.contact.distance=0.3,0.5 --sweep impact.cover.stiffness=800,1200 --sweep impact.cover.thickness=0.06,0.04)
same_both(grid.csv 0 impact --config ${S} --set impact.detection_delay=0.01 ${GRID} --format csv --jobs 2)
same_both(grid.json 0 impact --config ${S} --set impact.detection_delay=0.01 ${GRID} --jobs 3)
same_both(grid.shard 0 impact --config ${S} --sweep impact.human.speed=0.1:0.3:0.05 --sweep impact.cover.damping=0,100
          --set impact.human.mass=60 --format csv --shard 2/3 --no-header)
# every input error of the slice before any simulation, naming the point, on both paths
same_both(bad.mass 3 impact --config ${S} --sweep impact.human.mass=50,-1 --format csv)
same_both(bad.typo 3 impact --config ${S} --sweep impact.human.mas=50,60 --format csv)
same_both(bad.distance 3 impact --config ${S} --sweep impact.contact.distance=0.5,1.5)
same_both(bad.strategy 3 impact --config ${S} --sweep impact.human.speed=0.1,0.2 --sweep impact.strategy=hybrid,fast)
same_both(bad.base 3 impact --config ${S} --set robot.links.2.mass=-1 --sweep impact.human.mass=50,60)

# A robot.* key takes the full path: with the robot's own value (link3's 5 kg) its rows, without their
# first column, are the rows of the impact-only sweep on the fast path.
run_hs(fast e r FALSE impact --config ${S} --sweep impact.human.mass=40,75.5 --sweep impact.human.speed=0.2,0.45 --format csv)
run_hs(fb e r FALSE impact --config ${S} --sweep robot.links.2.mass=5 --sweep impact.human.mass=40,75.5
       --sweep impact.human.speed=0.2,0.45 --format csv)
string(REGEX REPLACE "\n$" "" fb "${fb}")
string(REPLACE "\n" ";" lines "${fb}")
set(fb "")
foreach(l IN LISTS lines)  # each row without its first column
  string(FIND "${l}" "," c)
  math(EXPR c "${c} + 1")
  string(SUBSTRING "${l}" ${c} -1 l)
  string(APPEND fb "${l}\n")
endforeach()
if(NOT fast STREQUAL fb OR fast STREQUAL "")
  message(FATAL_ERROR "robot.* fallback rows differ from the fast path's:\n${fb}\n---\n${fast}")
endif()
same_both(robot-key 0 impact --config ${S} --sweep robot.links.2.mass=4,5 --sweep impact.human.speed=0.2,0.45 --format csv)
message(STATUS "robot.* fallback: rows equal the fast path's")

# --points: the grid's scenarios as a list, in grid order, give the grid's bytes (CSV and JSON).
file(WRITE ${SCRATCH}/points.csv "impact.human.mass,impact.human.speed,impact.contact.distance\n")
foreach(m 40 75.5)
  foreach(v 0.2 0.45)
    foreach(d 0.3 0.5)
      file(APPEND ${SCRATCH}/points.csv "${m},${v},${d}\n")
    endforeach()
  endforeach()
endforeach()
foreach(fmt csv json)
  run_hs(g e r FALSE impact --config ${S} --sweep impact.human.mass=40,75.5 --sweep impact.human.speed=0.2,0.45
         --sweep impact.contact.distance=0.3,0.5 --format ${fmt})
  run_hs(p e r FALSE impact --config ${S} --points ${SCRATCH}/points.csv --format ${fmt} --jobs 2)
  if(NOT g STREQUAL p OR g STREQUAL "")
    message(FATAL_ERROR "--points (${fmt}) differs from the same grid:\n${p}\n---\n${g}")
  endif()
  same_both(points.${fmt} 0 impact --config ${S} --points ${SCRATCH}/points.csv --format ${fmt})
endforeach()
# --points sharded: the slices concatenate to the whole list
set(cat "")
foreach(k 1 2 3)
  set(nh "")
  if(k GREATER 1)
    set(nh --no-header)
  endif()
  run_hs(s e r FALSE impact --config ${S} --points ${SCRATCH}/points.csv --format csv --shard ${k}/3 ${nh})
  string(APPEND cat "${s}")
endforeach()
run_hs(whole e r FALSE impact --config ${S} --points ${SCRATCH}/points.csv --format csv)
if(NOT cat STREQUAL whole)
  message(FATAL_ERROR "--points --shard k/3 concatenated differ from the whole list")
endif()
message(STATUS "--points: the grid's bytes (CSV, JSON), on both paths, and its shards concatenate")
