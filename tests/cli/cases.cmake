# CLI test cases. Paths are relative to the source tree. Each golden file's reference is stated in
# tests/cli/expected/README.md (and in its "_reference" key).

# ---- golden outputs
hs_cli_test(info.ur3e.q1 ARGS info --config configs/robots/ur3e.json --q-deg 0,-120,-90,-150,-90,0
            EXPECTED tests/cli/expected/info-ur3e-q1.json REL 0 ABS 1e-3)
# --set robot=PATH switches a scenario's robot (docs/formats.md, overrides)
hs_cli_test(info.set-robot-switches ARGS info --config configs/scenarios/seed000-link3-hybrid.json
            --set robot=../robots/seed000-planar3-diffdrive.json
            EXPECTED tests/cli/expected/info-set-robot.json REL 1e-12 ABS 1e-12)
# review of issue 14, finding 5: "base" is a scenario key, so --set creates it (main: "did you mean 'name'?")
hs_cli_test(info.set-creates-base ARGS info --config configs/scenarios/seed000-link3-hybrid.json
            --set robot=../robots/seed000-planar3-diffdrive.json --set base.yaw_deg=30 EXIT 0)
hs_cli_test(bad.set-base-on-fixed-robot ARGS info --config configs/scenarios/seed000-link3-hybrid.json --set base.yaw_deg=30 EXIT 3
            STDERR_HAS "seed000-link3-hybrid.json: /base: the robot's base is fixed")
hs_cli_test(bad.set-top-level-typo ARGS info --config configs/scenarios/seed000-link3-hybrid.json --set bsae.yaw_deg=30 EXIT 3
            STDERR_HAS "--set bsae.yaw_deg: no key 'bsae' here; did you mean 'base'?")
hs_cli_test(info.two-link.csv ARGS info --config tests/cli/data/two-link-scenario.json --format csv
            EXPECTED tests/cli/expected/info-two-link.csv REL 1e-9 ABS 1e-12)

# ---- usage
hs_cli_test(usage.no-subcommand ARGS EXIT 2)
hs_cli_test(usage.unknown-option ARGS info --config configs/robots/ur3e.json --bogus EXIT 2)
hs_cli_test(usage.bad-format ARGS info --config configs/robots/ur3e.json --format xml EXIT 2)
hs_cli_test(usage.version ARGS --version)
hs_cli_test(usage.help ARGS --help)

# ---- bad input: exit 3, the file and the JSON path named in the message
set(B tests/cli/bad)
set(R tests/cli/data/two-link.json)
hs_cli_test(bad.missing-file ARGS info --config ${B}/does-not-exist.json EXIT 3
            STDERR_HAS "does-not-exist.json: cannot open file")
hs_cli_test(bad.empty ARGS info --config ${B}/empty.json EXIT 3 STDERR_HAS "empty.json: file is empty")
hs_cli_test(bad.not-json ARGS info --config ${B}/not-json.json EXIT 3 STDERR_HAS "not-json.json: not valid JSON")
hs_cli_test(bad.top-array ARGS info --config ${B}/top-array.json EXIT 3 STDERR_HAS "top-array.json: /: expected a JSON object")
hs_cli_test(bad.missing-format ARGS info --config ${B}/missing-format.json EXIT 3 STDERR_HAS "missing-format.json: /format: required")
hs_cli_test(bad.wrong-format ARGS info --config ${B}/wrong-format.json EXIT 3 STDERR_HAS "wrong-format.json: /format: expected")
hs_cli_test(bad.negative-mass ARGS info --config ${R} --set links.1.mass=-1 EXIT 3
            STDERR_HAS "two-link.json: /links/1/mass: must be > 0 (got -1)")
hs_cli_test(bad.zero-mass ARGS info --config ${R} --set links.0.mass=0 EXIT 3
            STDERR_HAS "two-link.json: /links/0/mass: must be > 0 (got 0)")
hs_cli_test(bad.mode-typo ARGS info --config ${R} --set joints.1.mode=activ EXIT 3
            STDERR_HAS "/joints/1/mode: unknown value 'activ'" "did you mean 'active'?")
hs_cli_test(bad.non-finite ARGS info --config ${R} --set links.0.shape.length=1e999 EXIT 3
            STDERR_HAS "two-link.json: /links/0/shape/length: --set links.0.shape.length: '1e999' must be a finite number")
hs_cli_test(bad.set-unknown-path ARGS info --config ${R} --set linkz.0.mass=1 EXIT 3
            STDERR_HAS "--set linkz.0.mass: no key 'linkz' here; did you mean 'links'?")
hs_cli_test(bad.set-index ARGS info --config ${R} --set links.5.mass=1 EXIT 3
            STDERR_HAS "two-link.json: /links: --set links.5.mass: '5' is not an index")
hs_cli_test(bad.unknown-key ARGS info --config ${B}/unknown-key.json EXIT 3
            STDERR_HAS "unknown-key.json: /links/0/mas: unknown key 'mas'; did you mean 'mass'?")
hs_cli_test(bad.duplicate-link ARGS info --config ${B}/duplicate-link.json EXIT 3
            STDERR_HAS "/links/1/name: duplicate link name 'l1'")
hs_cli_test(bad.unknown-parent ARGS info --config ${B}/unknown-parent.json EXIT 3
            STDERR_HAS "/joints/1/parent: unknown link 'l3'")
hs_cli_test(bad.cycle ARGS info --config ${B}/cycle.json EXIT 3
            STDERR_HAS "/joints/0: joint 'j1' is not connected to the base")
hs_cli_test(bad.non-unit-axis ARGS info --config ${B}/non-unit-axis.json EXIT 3
            STDERR_HAS "/joints/1/axis: must be a unit vector (norm 2)")
hs_cli_test(bad.detached-link ARGS info --config ${B}/detached-link.json EXIT 3
            STDERR_HAS "/links/2: link 'l3' has no joint connecting it to the base")
hs_cli_test(bad.hybrid-no-clutch ARGS info --config ${B}/hybrid-no-clutch.json EXIT 3
            STDERR_HAS "/joints/0/clutch: a hybrid joint needs")
hs_cli_test(bad.inertia ARGS info --config ${B}/bad-inertia.json EXIT 3
            STDERR_HAS "/links/0/inertia: principal moments violate the triangle inequality")
hs_cli_test(bad.dh-rows ARGS info --config ${B}/dh-rows.json EXIT 3
            STDERR_HAS "/dh/rows: expected one row per joint (2), got 1")
hs_cli_test(bad.tool-link ARGS info --config ${B}/tool-link.json EXIT 3 STDERR_HAS "/tool/link: unknown link 'l9'")
hs_cli_test(bad.fixed-base-mass ARGS info --config ${B}/fixed-base-mass.json EXIT 3 STDERR_HAS "/base/mass: a fixed base takes only")
hs_cli_test(bad.links-not-array ARGS info --config ${B}/links-not-array.json EXIT 3 STDERR_HAS "/links: expected an array, got an object")
hs_cli_test(bad.negative-damping ARGS info --config ${B}/negative-damping.json EXIT 3 STDERR_HAS "/joints/0/damping: must be >= 0 (got -0.5)")
hs_cli_test(bad.q-count ARGS info --config ${B}/q-count.json EXIT 3 STDERR_HAS "q-count.json: /q_deg: expected 2 values (one per joint: j1, j2), got 3")
hs_cli_test(bad.q-limit ARGS info --config ${B}/q-limit.json EXIT 3 STDERR_HAS "q-limit.json: /q_deg/1: joint 'j2' at")
hs_cli_test(bad.q-both ARGS info --config ${B}/q-both.json EXIT 3 STDERR_HAS "q-both.json: /q_deg: give either 'q' or 'q_deg'")
hs_cli_test(bad.robot-missing-file ARGS info --config ${B}/robot-missing-file.json EXIT 3
            STDERR_HAS "robot-missing-file.json: /robot: cannot load robot" "nope.json: cannot open file")
hs_cli_test(bad.scenario-unknown-key ARGS info --config ${B}/scenario-unknown-key.json EXIT 3
            STDERR_HAS "scenario-unknown-key.json: /impactt: unknown key 'impactt'")
hs_cli_test(bad.base-pose-fixed ARGS info --config ${B}/base-pose-fixed.json EXIT 3
            STDERR_HAS "base-pose-fixed.json: /base: the robot's base is fixed")
hs_cli_test(bad.q-option-count ARGS info --config ${R} --q 0,1,2 EXIT 3 STDERR_HAS "--q: expected 2 values")
hs_cli_test(bad.validate-mixed ARGS validate ${R} ${B}/cycle.json EXIT 3)

# ---- impact (seed 000 sec. 4.2; references in tests/cli/expected/README.md)
set(S000 configs/scenarios/seed000-link3-hybrid.json)
hs_cli_test(impact.seed000.sweep.csv
            ARGS impact --config ${S000} --format csv --sweep impact.contact.distance=0.3,0.5,0.7
                 --sweep impact.strategy=instant,hybrid,rigid
            EXPECTED tests/cli/expected/seed000-sec42-sweep.csv REL 2e-3 ABS 1e-6)
hs_cli_test(impact.seed000.l05-instant.json ARGS impact --config ${S000} --set impact.strategy=instant
            EXPECTED tests/cli/expected/impact-seed000-l05-instant.json REL 1e-3 ABS 1e-6)
# issue 14: a free diff-drive base rolls but does not slide (hand derivation: m_e = I_yaw / d^2)
hs_cli_test(impact.seed000.diffdrive-free-sideways.json
            ARGS impact --config ${S000} --set robot=../robots/seed000-planar3-diffdrive.json --set impact.base=free
                 --set impact.strategy=rigid --set impact.contact.link=link1 --set impact.contact.distance=0.1
                 --set impact.cover.thickness=0.3
            EXPECTED tests/cli/expected/impact-seed000-diffdrive-free-sideways.json REL 1e-4 ABS 1e-9)
# issue 14: a driven push into a barrier cut by duration says so, and fails
hs_cli_test(impact.seed001.rising-at-end ARGS impact --config configs/scenarios/seed001-config1-solid.json
            STDERR_HAS "with the contact force still rising" "verdict fail")
# review of issue 14, finding 1: a base driven into the barrier fails however the window ends (here the
# arm has bounced off at 0.05 s: main passed it without a warning); the warnings are in the JSON too
hs_cli_test(impact.seed001.driven.json ARGS impact --config configs/scenarios/seed001-config1-solid.json --set impact.duration=0.05
            EXPECTED tests/cli/expected/impact-seed001-driven.json STDERR_HAS "driven_into_contact")
hs_cli_test(impact.seed001.driven-check ARGS impact --config configs/scenarios/seed001-config1-solid.json
            --set impact.force_limit=iso15066:hand-fingers --set impact.settle_time=0.005 --check EXIT 4 STDERR_HAS "driven_into_contact")
hs_cli_test(impact.check-fails ARGS impact --config ${S000} --check EXIT 4 STDERR_HAS "exceeds the force limit")
hs_cli_test(impact.check-passes ARGS impact --config ${S000} --set impact.strategy=instant --check EXIT 0)
hs_cli_test(impact.series-plot ARGS impact --config ${S000} --series ${CLI_OUT}/impact-series.csv --plot ${CLI_OUT}/impact.svg)
hs_cli_test(impact.experiment ARGS impact --config configs/scenarios/seed000-experiment.json)
# issue 17: a cover that bottoms out (shipped scenario; bad bottoming keys exit 3 with the path)
hs_cli_test(impact.bottoming.check ARGS impact --config configs/scenarios/seed000-link3-bottoming.json --check EXIT 4
            STDERR_HAS "the cover bottomed out" "upper-arm-elbow")
hs_cli_test(bad.impact.bottom-stiffness ARGS impact --config ${S000} --set impact.bottom_stiffness=-1 EXIT 3
            STDERR_HAS "seed000-link3-hybrid.json: /impact/bottom_stiffness: must be > 0")
hs_cli_test(bad.impact.usable-compression ARGS impact --config ${S000} --set impact.cover.thickness=0.06
            --set impact.cover.usable_compression=0.1 EXIT 3 STDERR_HAS "/impact/cover/usable_compression: must not exceed")
hs_cli_same(impact.jobs-deterministic
            ARGS1 impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.0:0.1 --jobs 1
            ARGS2 impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.0:0.1 --jobs 2)
hs_cli_same(impact.jobs-deterministic-4
            ARGS1 impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.0:0.1 --sweep impact.contact.distance=0.3,0.7 --jobs 1
            ARGS2 impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.0:0.1 --sweep impact.contact.distance=0.3,0.7 --jobs 4)
hs_cli_same(impact.jobs-deterministic-json
            ARGS1 impact --config ${S000} --sweep impact.human.speed=0.2,0.4,0.6 --jobs 1
            ARGS2 impact --config ${S000} --sweep impact.human.speed=0.2,0.4,0.6 --jobs 4)
# more than one chunk (128 scenarios): 201 points, 1 vs 3 threads, CSV and JSON, and the Simbody path
hs_cli_same(impact.jobs-deterministic-chunks
            ARGS1 impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.1:0.005 --jobs 1
            ARGS2 impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.1:0.005 --jobs 3)
hs_cli_same(impact.jobs-deterministic-chunks-json
            ARGS1 impact --config ${S000} --sweep impact.human.speed=0.1:1.1:0.005 --jobs 1
            ARGS2 impact --config ${S000} --sweep impact.human.speed=0.1:1.1:0.005 --jobs 3)
hs_cli_same(impact.jobs-deterministic-simbody
            ARGS1 impact --config ${S000} --set impact.integrator=simbody --format csv --sweep impact.human.speed=0.1:1.0:0.1 --jobs 1
            ARGS2 impact --config ${S000} --set impact.integrator=simbody --format csv --sweep impact.human.speed=0.1:1.0:0.1 --jobs 2)
hs_cli_shards(impact.shards-chunks 3 ARGS impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.1:0.005 --jobs 2)
hs_cli_test(bad.impact.sweep-point-named ARGS impact --config ${S000} --set impact.integrator=reduced --format csv
            --sweep impact.human.speed=0.2,0.4 --sweep robot.joints.0.type=revolute,prismatic EXIT 3 STDERR_HAS "(sweep point 2)")
# 23 scenarios in 4 slices (uneven sizes 5, 6, 6, 6) and in 23 slices of one
hs_cli_shards(impact.shards-4 4 ARGS impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.2:0.05 --jobs 2)
hs_cli_shards(impact.shards-23 23 ARGS impact --config ${S000} --format csv --sweep impact.human.speed=0.1:1.2:0.05)
# more slices than scenarios: the first slices are empty (the first one still prints the header)
hs_cli_shards(impact.shards-empty 9 ARGS impact --config ${S000} --format csv --sweep impact.human.speed=0.2,0.4,0.6,0.8)
hs_cli_test(bad.impact.shard ARGS impact --config ${S000} --format csv --sweep impact.human.speed=0.1,0.2 --shard 3/2 EXIT 3
            STDERR_HAS "--shard: expected K/N with 1 <= K <= N")
hs_cli_test(bad.impact.shard-json ARGS impact --config ${S000} --sweep impact.human.speed=0.1,0.2 --shard 1/2 EXIT 3
            STDERR_HAS "--shard: needs --format csv")
foreach(s seed001-config1-solid seed001-config2-solid seed001-config1-hollow seed001-config2-hollow)
  hs_cli_test(impact.${s} ARGS impact --config configs/scenarios/${s}.json)
endforeach()

# ---- impact bad input: exit 3 with the JSON path
hs_cli_test(bad.impact.beyond-link ARGS impact --config ${S000} --set impact.contact.distance=1.2 EXIT 3
            STDERR_HAS "seed000-link3-hybrid.json: /impact/contact/distance: the contact point is beyond the link: 1.2 m > length 1 m")
hs_cli_test(bad.impact.zero-mass ARGS impact --config ${S000} --set impact.human.mass=0 EXIT 3
            STDERR_HAS "/impact/human/mass: must be > 0 (got 0)")
hs_cli_test(bad.impact.negative-speed ARGS impact --config ${S000} --set impact.human.speed=-0.5 EXIT 3
            STDERR_HAS "/impact/human/speed: must be > 0 (got -0.5)")
hs_cli_test(bad.impact.robot-mass ARGS impact --config ${S000} --set robot.links.2.mass=-5 EXIT 3
            STDERR_HAS "seed000-planar3-fixed.json: /links/2/mass: must be > 0 (got -5)")
hs_cli_test(bad.impact.unknown-link ARGS impact --config ${S000} --set impact.contact.link=link4 EXIT 3
            STDERR_HAS "/impact/contact/link: unknown link 'link4'; did you mean")
hs_cli_test(bad.impact.sweep-unknown-key ARGS impact --config ${S000} --sweep impact.humn.speed=0.1,0.2 EXIT 3
            STDERR_HAS "/impact: --set impact.humn.speed: no key 'humn' here; did you mean 'human'?")
hs_cli_test(bad.impact.sweep-unknown-leaf ARGS impact --config ${S000} --sweep impact.human.sped=0.1,0.2 EXIT 3
            STDERR_HAS "/impact/human/sped: unknown key 'sped'; did you mean 'speed'?" "(sweep point impact.human.sped=0.1)")
hs_cli_test(bad.impact.sweep-empty ARGS impact --config ${S000} --sweep impact.human.speed=1:0.5:0.1 EXIT 3
            STDERR_HAS "--sweep impact.human.speed: empty sweep range")
hs_cli_test(bad.impact.no-block ARGS impact --config configs/scenarios/ur3e-q1.json EXIT 3
            STDERR_HAS "ur3e-q1.json: /impact: the scenario has no \"impact\" block")
hs_cli_test(bad.impact.strategy ARGS impact --config ${S000} --set impact.strategy=hybird EXIT 3
            STDERR_HAS "/impact/strategy: unknown value 'hybird'")
hs_cli_test(usage.impact.series-with-sweep ARGS impact --config ${S000} --sweep impact.human.speed=0.1,0.2 --series x.csv EXIT 3
            STDERR_HAS "a time series needs a single scenario")

# ---- documentation: a man page per subcommand
add_test(NAME cli.man-pages COMMAND ${CMAKE_COMMAND} -DHSTOOL=$<TARGET_FILE:hs-tool> -DSRC=${PROJECT_SOURCE_DIR}
         -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/man_pages.cmake)

# ---- ISO/TS 15066 (issue 4)
hs_cli_test(speed-limit.slider.json ARGS speed-limit --config tests/cli/data/slider-speed-limit.json
            EXPECTED tests/cli/expected/speed-limit-slider.json REL 5e-4 ABS 1e-9)
hs_cli_test(speed-limit.check ARGS speed-limit --config tests/cli/data/slider-speed-limit.json --check EXIT 4
            STDERR_HAS "exceeds its ISO/TS 15066 limit")
hs_cli_test(limits.csv ARGS limits --format csv)
hs_cli_test(limits.region ARGS limits --region hand-fingers)
hs_cli_test(bad.limits.region ARGS limits --region hnd EXIT 3 STDERR_HAS "--region: unknown body region 'hnd'")
hs_cli_test(bad.speed-limit.region ARGS speed-limit --config tests/cli/data/slider-speed-limit.json --set speed_limit.regions.0=chst
            EXIT 3 STDERR_HAS "slider-speed-limit.json: /speed_limit/regions/0: unknown body region 'chst'" "did you mean 'chest'?")
hs_cli_test(bad.speed-limit.area ARGS speed-limit --config tests/cli/data/slider-speed-limit.json --set speed_limit.contact_area_cm2=-1
            EXIT 3 STDERR_HAS "/speed_limit/contact_area_cm2: must be > 0 (got -1)")
hs_cli_test(bad.impact.no-transient ARGS impact --config configs/scenarios/seed000-link3-hybrid.json --set impact.force_limit=iso15066:face
            EXIT 3 STDERR_HAS "/impact/force_limit: ISO/TS 15066 permits no transient contact for 'face'")
hs_cli_test(speed-limit.trajectory.csv ARGS speed-limit --config tests/cli/data/slider-speed-limit.json
            --trajectory tests/cli/data/slider-traj.csv --format csv
            EXPECTED tests/cli/expected/speed-limit-slider-traj.csv REL 1e-9 ABS 1e-12)
hs_cli_test(bad.speed-limit.trajectory-column ARGS speed-limit --config tests/cli/data/slider-speed-limit.json
            --trajectory tests/cli/data/two-link.json EXIT 3 STDERR_HAS "two-link.json: line 1: unknown column")

# ---- cover-thickness (issue 5)
set(SC000 configs/scenarios/seed000-cover-thickness.json)
hs_cli_test(cover.seed000.json ARGS cover-thickness --config ${SC000} EXPECTED tests/cli/expected/cover-seed000.json REL 2e-3 ABS 1e-6)
hs_cli_test(cover.seed000.csv-series ARGS cover-thickness --config ${SC000} --format csv --series ${CLI_OUT}/cover-series.csv
            --plot ${CLI_OUT}/cover.svg --jobs 2)
hs_cli_test(cover.check ARGS cover-thickness --config ${SC000} --check EXIT 4 STDERR_HAS "no thickness of this material")
hs_cli_test(cover.collide ARGS cover-thickness --config ${SC000} --set cover_thickness.configurations_deg.1.1=150
            --set cover_thickness.configurations_deg.1.2=150 STDERR_HAS "covers of link3/link1 overlap")
hs_cli_test(bad.cover.ratio ARGS cover-thickness --config ${SC000} --set cover_thickness.usable_ratio=0 EXIT 3
            STDERR_HAS "seed000-cover-thickness.json: /cover_thickness/usable_ratio: must be in (0, 1] (got 0)")
hs_cli_test(bad.cover.ratio-negative ARGS cover-thickness --config ${SC000} --set cover_thickness.usable_ratio=-0.2 EXIT 3
            STDERR_HAS "/cover_thickness/usable_ratio: must be in (0, 1] (got -0.2)")
hs_cli_test(bad.cover.empty-speeds ARGS cover-thickness --config ${SC000} --set cover_thickness.speeds.to=0.05 EXIT 3
            STDERR_HAS "/cover_thickness/speeds: empty range: to (0.05) < from (0.1)")
hs_cli_test(bad.cover.no-geometry ARGS cover-thickness --config tests/cli/data/cover-no-shape.json EXIT 3
            STDERR_HAS "cover-no-shape.json: /cover_thickness/clearance: link 'l1' has a cover but no shape")
hs_cli_test(bad.cover.no-impact ARGS cover-thickness --config configs/scenarios/ur3e-q1.json EXIT 3
            STDERR_HAS "ur3e-q1.json: /impact: cover-thickness simulates the scenario's")

# ---- passive-select (issue 6)
hs_cli_test(passive-select.seed004.json ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            EXPECTED tests/cli/expected/passive-select-seed004.json REL 1e-6 ABS 1e-9)
hs_cli_test(passive-select.seed000.json ARGS passive-select --config configs/scenarios/seed000-passive-select.json
            EXPECTED tests/cli/expected/passive-select-seed000.json REL 1e-3 ABS 1e-6)
hs_cli_test(passive-select.sets.csv ARGS passive-select --config configs/scenarios/seed004-passive-select.json --max-passive 2 --format csv)
hs_cli_test(bad.passive-select.link ARGS passive-select --config configs/scenarios/seed000-passive-select.json
            --set impact.contact.link=link9 EXIT 3 STDERR_HAS "seed000-passive-select.json: /impact/contact/link: unknown link 'link9'")
hs_cli_test(bad.passive-select.wrench ARGS passive-select --config configs/scenarios/seed004-passive-select.json --wrench 1,2,3 EXIT 3
            STDERR_HAS "--wrench: expected 6 values")
hs_cli_test(bad.passive-select.max ARGS passive-select --config configs/scenarios/seed004-passive-select.json --max-passive 4 EXIT 3
            STDERR_HAS "--max-passive: larger than the number of candidate joints (3)")

# ---- regressions from the review of issues 2-6
hs_cli_test(bad.impact.braked-moving-base ARGS impact --config configs/scenarios/seed001-config1-solid.json --set impact.base=braked
            EXIT 3 STDERR_HAS "seed001-config1-solid.json: /impact/base: the scenario gives the base a velocity")
hs_cli_test(impact.bottomed-out-fails ARGS impact --config configs/scenarios/seed000-link3-hybrid.json --set impact.strategy=rigid
            --set impact.force_limit=100 --check EXIT 4 STDERR_HAS "the cover bottomed out")
hs_cli_test(bad.impact.no-inertia ARGS impact --config tests/cli/data/no-inertia-scenario.json EXIT 3
            STDERR_HAS "no-inertia.json: /links/1: link 'l2' has no inertia about joint 'j2'")
hs_cli_test(bad.impact.max-step ARGS impact --config configs/scenarios/seed000-link3-hybrid.json --set impact.max_step=1e-300 EXIT 3
            STDERR_HAS "/impact/max_step: must be 0 (automatic) or >= 1e-7 s")
hs_cli_test(bad.sweep.grid-too-large ARGS impact --config configs/scenarios/seed000-link3-hybrid.json
            --sweep impact.human.speed=1:40000:1 --sweep impact.human.mass=1:40000:1 EXIT 3 STDERR_HAS "at most 10^9 in one grid")
hs_cli_test(bad.passive-select.impact-type ARGS passive-select --config configs/scenarios/seed000-passive-select.json
            --set impact.contact.distance="\"0.5\"" EXIT 3 STDERR_HAS "/impact/contact/distance: expected a number, got a string")

# ---- manipulability (issue 7, indices only)
hs_cli_test(manipulability.ur3e.q1 ARGS manipulability --config configs/robots/ur3e.json --q-deg 0,-120,-90,-150,-90,0
            EXPECTED tests/cli/expected/manipulability-ur3e-q1.json REL 0 ABS 1e-3)
hs_cli_test(manipulability.csv ARGS manipulability --config configs/robots/ur3e.json --axes trans --format csv)
hs_cli_test(bad.manipulability.q-count ARGS manipulability --config configs/robots/ur3e.json --q 0,1 EXIT 3 STDERR_HAS "--q: expected 6 values")
hs_cli_test(bad.manipulability.q-limit ARGS manipulability --config tests/cli/data/two-link.json --q-deg 0,170 EXIT 3
            STDERR_HAS "--q-deg: joint 'j2' at" "outside its limits")
# issue 14 item 5: no torque limits: the indices, F2 and F null with a note; W_lim by --set on a scenario
hs_cli_test(manipulability.no-torque-limits ARGS manipulability --config configs/robots/seed000-planar3-fixed.json --axes planar
            --q-deg 30,60,-45 EXPECTED tests/cli/expected/manipulability-seed000-no-limits.json REL 1e-9 ABS 1e-12)
hs_cli_test(manipulability.set-w-lim ARGS manipulability --config configs/scenarios/seed000-planar3-posture.json
            --set manipulability.W_lim.0=0.1 --set manipulability.W_lim.1=0.2 --set manipulability.W_lim.2=0.5 --set manipulability.delta=[1,0,0]
            EXPECTED tests/cli/expected/manipulability-seed000-set-w-lim.json REL 1e-9 ABS 1e-12)
hs_cli_test(bad.manipulability.set-on-robot-file ARGS manipulability --config configs/robots/seed000-planar3-fixed.json
            --set manipulability.W_lim.0=0.1 EXIT 3 STDERR_HAS "seed000-planar3-fixed.json: --set manipulability.W_lim.0: a robot file has no")
hs_cli_test(bad.manipulability.optimize-no-w-lim ARGS manipulability --config tests/cli/data/two-link.json --optimize EXIT 3
            STDERR_HAS "--optimize: maximizes seed 003's F, which needs W_lim (seed 003 eq. 30, diag(1/tau_lim)), and joints 'j1', 'j2' have no torque limit")
hs_cli_test(manipulability.grid ARGS manipulability --config configs/robots/ur3e.json --grid shoulder_lift_deg=-180:0:30
            --grid elbow=-1,0,1 --format csv)
hs_cli_test(bad.manipulability.grid-joint ARGS manipulability --config configs/robots/ur3e.json --grid shoulder_lft=0,1 EXIT 3
            STDERR_HAS "--grid: unknown joint 'shoulder_lft'")
hs_cli_test(manipulability.optimize ARGS manipulability --config configs/scenarios/ur3e-scout-optimize.json --optimize --iterations 50
            --series ${CLI_OUT}/optimize-F.csv)

# ---- recovery-plan (issue 8)
hs_cli_test(recovery.simulation1 ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json
            EXPECTED tests/cli/expected/recovery-simulation1.json REL 0 ABS 1e-3)
hs_cli_test(recovery.experiment ARGS recovery-plan --config configs/scenarios/seed000-experiment-recovery.json --check
            EXPECTED tests/cli/expected/recovery-experiment.json REL 0 ABS 1e-3 EXIT 4)
hs_cli_test(recovery.plan-only.csv ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json --plan-only --format csv)
hs_cli_test(recovery.series-plot ARGS recovery-plan --config configs/scenarios/seed000-experiment-recovery.json
            --series ${CMAKE_CURRENT_BINARY_DIR}/recovery-series.csv --plot ${CMAKE_CURRENT_BINARY_DIR}/recovery-paths.svg)
hs_cli_test(bad.recovery.not-hybrid ARGS recovery-plan --config tests/cli/data/recovery-active-joint.json EXIT 3
            STDERR_HAS "recovery-active-joint.json: /recovery/collision_link: the joint of link 'link3', 'elbow', is active: only a hybrid")
hs_cli_test(bad.recovery.plan-time ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json
            --set recovery.times_s.rotate=0 EXIT 3 STDERR_HAS "/recovery/times_s/rotate: must be > 0")
hs_cli_test(bad.recovery.two-targets ARGS recovery-plan --config tests/cli/data/recovery-two-targets.json EXIT 3
            STDERR_HAS "recovery-two-targets.json: /recovery/target: give exactly one of")
# the closed loop (the default) on the issue-14 base-assisted case is still over the base's limits
hs_cli_test(bad.recovery.base-limits-closed-loop ARGS recovery-plan --config tests/cli/data/recovery-base-assisted.json EXIT 1
            STDERR_HAS "infeasible: the recovery exceeds" "of configs/robots/seed000-planar3-diffdrive.json")
hs_cli_test(bad.recovery.control ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json --set recovery.control=closed EXIT 3
            STDERR_HAS "seed000-simulation1-recovery.json: /recovery/control: unknown value 'closed'" "did you mean 'closed-loop'")
hs_cli_test(bad.recovery.robustness-type ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json --set recovery.robustness=3 EXIT 3
            STDERR_HAS "/recovery/robustness: expected false (no robustness check) or an object")
hs_cli_test(bad.recovery.robustness-delay ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json --set recovery.robustness.delay_s=1 EXIT 3
            STDERR_HAS "/recovery/robustness/delay_s: must be in [0, 0.1] (got 1)")
hs_cli_test(bad.recovery.robustness-key ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json --set recovery.robustness.mass_errr=0.1 EXIT 3
            STDERR_HAS "/recovery/robustness/mass_errr: unknown key 'mass_errr'; did you mean 'mass_error'?")
# seed 000 Simulation II (issue 20): the tool back within 1 cm of (1.9546, 1.1671) m by 20 s (the
# paper's goal and time; the issue's 1 cm), at rest; its robustness runs are not all recovered (exit 4
# with --check). With seed000-planar3-diffdrive.json's assumed base limits it is infeasible (exit 1).
hs_cli_test(recovery.simulation2 ARGS recovery-plan --config configs/scenarios/seed000-simulation2-recovery.json --check
            EXPECTED tests/cli/expected/recovery-simulation2.json REL 0 ABS 0.01 EXIT 4)
hs_cli_test(recovery.simulation2-base-limits ARGS recovery-plan --config configs/scenarios/seed000-simulation2-recovery.json
            --set robot.base.limits.speed_m_per_s=1 --set robot.base.limits.acceleration_m_per_s2=1 --set robot.base.limits.yaw_rate_rad_per_s=1
            --set robot.base.limits.wheel_speed_rad_per_s=10 EXIT 1
            STDERR_HAS "infeasible: the recovery exceeds" "base.limits.acceleration_m_per_s2 = 1 m/s^2")
hs_cli_test(bad.recovery.no-block ARGS recovery-plan --config configs/scenarios/seed000-planar3-posture.json EXIT 3
            STDERR_HAS "seed000-planar3-posture.json: /recovery: recovery-plan needs a \"recovery\" block")
hs_cli_test(bad.recovery.infeasible-dof ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json
            --set recovery.collision_link=link2 EXIT 1 STDERR_HAS "infeasible: 1 active joint(s) left proximal to 'j2' and the base is fixed")
hs_cli_test(bad.recovery.unreachable ARGS recovery-plan --config tests/cli/data/recovery-unreachable.json EXIT 1
            STDERR_HAS "infeasible: the target puts the passive joint 'j3' at")
# issue 14 item 4: a base-assisted plan over the robot's base.limits is infeasible; an integrator
# failure is an analysis error without Simbody's text
hs_cli_test(bad.recovery.base-limits ARGS recovery-plan --config tests/cli/data/recovery-base-assisted.json --set recovery.control=open-loop EXIT 1
            STDERR_HAS "infeasible: the recovery exceeds 5 limits of configs/robots/seed000-planar3-diffdrive.json"
            "the base speed exceeds base.limits.speed_m_per_s = 1 m/s first at t = 0.1465 s in the stop phase (0 to 2 s)" "peak 4.02 m/s"
            "the base acceleration exceeds base.limits.acceleration_m_per_s2 = 1 m/s^2 first at t = 0.007222 s")
hs_cli_test(bad.recovery.base-limits-stop5 ARGS recovery-plan --config tests/cli/data/recovery-base-assisted.json --set recovery.times_s.stop=5 --set recovery.control=open-loop
            EXIT 1 STDERR_HAS "infeasible: the recovery exceeds" "(then the recovery simulation failed while simulating the stop phase (0 to 5 s) at t = 2.856 s"
            STDERR_NOT "SimTK" "Unable to advance")
hs_cli_test(bad.recovery.integrator ARGS recovery-plan --config tests/cli/data/recovery-base-assisted.json --set recovery.times_s.stop=5 --set recovery.control=open-loop
            --set robot.base.limits.speed_m_per_s=1e9 --set robot.base.limits.acceleration_m_per_s2=1e21
            --set robot.base.limits.yaw_rate_rad_per_s=1e9 --set robot.base.limits.wheel_speed_rad_per_s=1e9
            EXIT 1 STDERR_HAS "analysis failed: the recovery simulation failed while simulating the stop phase (0 to 5 s) at t = 2.856 s: the integrator could not"
            STDERR_NOT "SimTK" "Unable to advance" ".cpp")
hs_cli_test(bad.recovery.no-sim-series ARGS recovery-plan --config configs/scenarios/seed000-simulation1-recovery.json --plan-only --series x.csv EXIT 3
            STDERR_HAS "need the simulation")

# ---- admittance (issue 9)
hs_cli_test(admittance.step ARGS admittance --config tests/cli/data/admittance-step.json
            EXPECTED tests/cli/expected/admittance-step.json REL 0 ABS 1e-6)
hs_cli_test(admittance.walk.csv ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --format csv
            --series ${CMAKE_CURRENT_BINARY_DIR}/admittance-series.csv)
hs_cli_test(bad.admittance.csv-row ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --force-csv tests/cli/data/admittance-bad.csv
            EXIT 3 STDERR_HAS "admittance-bad.csv: line 3: column Fy_N: 'abc' is not a finite decimal number")
hs_cli_test(bad.admittance.negative-mass ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --set admittance.z.mass_kg=-500
            EXIT 3 STDERR_HAS "ur3e-scout-admittance.json: /admittance/z/mass_kg: must be > 0")
hs_cli_test(bad.admittance.negative-damping ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json
            --set admittance.params.C0_Ns_per_m=-50 EXIT 3 STDERR_HAS "/admittance/params/C0_Ns_per_m: must be > 0")
hs_cli_test(bad.admittance.method ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --method V EXIT 3
            STDERR_HAS "--method: unknown method 'V'")
# a list of 10000 "I" ran method I 10000 times (past 120 s under ASan): each method at most once
hs_cli_test(bad.admittance.method-twice ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --set "admittance.methods=[\"I\", \"II\", \"I\"]"
            EXIT 3 STDERR_HAS "ur3e-scout-admittance.json: /admittance/methods/2: method \"I\" is listed twice")
hs_cli_test(bad.admittance.method-option-twice ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --method I,IV,IV
            EXIT 3 STDERR_HAS "--method: method 'IV' is listed twice")
hs_cli_test(bad.admittance.no-input ARGS admittance --config tests/cli/data/two-link.json EXIT 3 STDERR_HAS "/admittance/input: required")

# issue 15: limits (docs/formats.md "Limits"); each failed on main as noted
# item 1: 1e17 s / 0.002 s overflowed llround to a negative count past the cap: SIGSEGV
hs_cli_test(bad.admittance.duration-overflow ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json
            --set admittance.input.duration_s=1e17 EXIT 3
            STDERR_HAS "ur3e-scout-admittance.json: /admittance/input/duration_s: duration_s / control_period_s = 5e+19 control periods, more than the 1e+06 allowed")
# item 15: a two-row CSV spanning 5000 s = 2.5e6 periods of 2 ms (1e9 s grew until bad_alloc; main ran this one)
hs_cli_test(bad.admittance.csv-span ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --force-csv tests/cli/data/admittance-long.csv
            --method I EXIT 3 TIMEOUT 120
            STDERR_HAS "admittance-long.csv: t_s spans 5000 s = 2.5e+06 control periods of 0.002 s, more than the 1e+06 allowed")

# ---- impedance (issue 9)
hs_cli_test(impedance.two-link ARGS impedance --config tests/cli/data/impedance-two-link.json
            EXPECTED tests/cli/expected/impedance-two-link.json REL 0 ABS 1e-4)
hs_cli_test(impedance.ur3e-scout.csv ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json --format csv
            --series ${CMAKE_CURRENT_BINARY_DIR}/impedance-series.csv)
hs_cli_test(bad.impedance.zeta ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json --set impedance.damping_ratio=0 EXIT 3
            STDERR_HAS "ur3e-scout-impedance.json: /impedance/damping_ratio: must be > 0")
hs_cli_test(bad.impedance.stiffness ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json --set impedance.stiffness_N_per_m=-5 EXIT 3
            STDERR_HAS "/impedance/stiffness_N_per_m: must be > 0")
hs_cli_test(bad.impedance.platform-mass ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json --set impedance.platform.mass.0=-30 EXIT 3
            STDERR_HAS "/impedance/platform/mass/0: must be > 0")
# issue 15
# item 2: a slider base (one q): main read the planar q[1], q[2] of every moving base, a Simbody assertion (SIGABRT)
hs_cli_test(impedance.slider-base ARGS impedance --config configs/scenarios/seed001-config2-solid.json --format csv)
# item 3: a singular start: main went on with a 0 x 0 task inertia (Eigen assertion under ASan) before its message
hs_cli_test(bad.impedance.singular-start ARGS impedance --config configs/scenarios/seed000-link3-hybrid.json EXIT 1
            STDERR_HAS "the start configuration q = [0, 0, 0] rad is singular for the task axes x, y, z")
# item 14: a 100 m lever from the platform to the arm makes the loop stiff: main ran for minutes; the step budget
# (2000 + 5 x the 212 steps the samples and modes need) stops it in about a second
hs_cli_test(bad.impedance.step-budget ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json
            --set robot.base.mount.xyz.1=100 --set impedance.duration_s=0.3 EXIT 1 TIMEOUT 60
            STDERR_HAS "the impedance simulation needed more than its budget of 3060 integrator steps" STDERR_NOT "SimTK")
# the stiffness check before any step: K = 1e12 N/m needs about 1e6 steps (main: minutes)
hs_cli_test(bad.impedance.too-stiff ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json
            --set impedance.stiffness_N_per_m=1e12 EXIT 1 TIMEOUT 60 STDERR_HAS "the closed loop is too stiff to simulate")
hs_cli_test(bad.impedance.sample-count ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json
            --set impedance.duration_s=1e308 --set impedance.sample_s=1e-300 EXIT 3
            STDERR_HAS "/impedance/sample_s: duration_s / sample_s = inf samples, more than the 100000 allowed")
# Simbody's own text never reaches the user (main printed "SimTK Exception thrown at MassProperties.h:542: ...")
# (these three reached Simbody before the loader's ranges, issue 15 item 16; now refused at the path)
hs_cli_test(bad.impedance.simbody-wrapped ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json --set robot.base.com.0=1e17 EXIT 3
            STDERR_HAS "ur3e-scout.json: /base/com/0: must be at most 1000 m" STDERR_NOT "SimTK" "Required condition")
hs_cli_test(bad.impedance.infinite-gravity ARGS impedance --config configs/scenarios/ur3e-scout-impedance.json --set robot.gravity.2=1e308 EXIT 3
            STDERR_HAS "ur3e-scout.json: /gravity/2: must be at most 100" STDERR_NOT "SimTK")
hs_cli_test(bad.admittance.simbody-wrapped ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json --set robot.base.com.0=1e17
            --method IV EXIT 3 STDERR_HAS "ur3e-scout.json: /base/com/0: must be at most 1000 m" STDERR_NOT "SimTK" "Required condition")
hs_cli_test(bad.impedance.fixed-platform ARGS impedance --config tests/cli/data/impedance-two-link.json --set "impedance.platform={}" EXIT 3
            STDERR_HAS "impedance-two-link.json: /impedance/platform: the robot's base is fixed")

# ---- robustness (issue 15): each case fails on the code before it (see tests/unit/test_robustness.cpp too)
set(S0 configs/scenarios/seed000-link3-hybrid.json)
hs_cli_test(bad.deep-nesting ARGS info --config ${B}/deep-nesting.json EXIT 3                      # item 4
            STDERR_HAS "deep-nesting.json: /notes/0/0/0" "nested deeper than 64 levels")
hs_cli_test(bad.duplicate-key ARGS impact --config ${B}/duplicate-key.json EXIT 3                   # item 7
            STDERR_HAS "duplicate-key.json: /impact/force_limit: duplicate key 'force_limit'")
hs_cli_test(output.stdout-full ARGS info --config configs/robots/ur3e.json STDOUT /dev/full EXIT 1  # item 5
            STDERR_HAS "<stdout>: write failed")
hs_cli_test(output.file-full ARGS info --config configs/robots/ur3e.json -o /dev/full EXIT 1       # item 5
            STDERR_HAS "/dev/full: write failed")
hs_cli_test(output.series-full ARGS impact --config ${S0} --series /dev/full -o /dev/null EXIT 1  # item 5
            STDERR_HAS "/dev/full: write failed")
hs_cli_test(output.plot-full ARGS impact --config ${S0} --plot /dev/full -o /dev/null EXIT 1      # item 5
            STDERR_HAS "/dev/full: write failed")
hs_cli_script(output.in-place-and-failed-sweep run_inplace.cmake)                                 # items 6, 13
hs_cli_test(bad.sweep-twice ARGS impact --config ${S0} --sweep impact.human.speed=0.1,0.2          # item 8
            --sweep impact.human.speed=0.3,0.4 EXIT 3 STDERR_HAS "--sweep impact.human.speed: this key is swept twice")
hs_cli_test(bad.set-and-sweep ARGS impact --config ${S0} --set impact.human.speed=0.4              # item 8
            --sweep impact.human.speed=0.3,0.4 EXIT 3 STDERR_HAS "--set impact.human.speed: this key is also swept")
hs_cli_test(sweep.full-precision ARGS impact --config ${S0} --format csv                           # item 9
            --sweep impact.human.mass=1000000000000000:1000000000000005:1
            EXPECTED tests/cli/expected/sweep-full-precision.csv REL 0 ABS 0)
hs_cli_test(bad.robot-file-limits ARGS manipulability --config configs/robots/ur3e.json            # item 10
            --set joints.3.limits.lower_deg=10 --set joints.3.limits.upper_deg=20 EXIT 3
            STDERR_HAS "ur3e.json: /joints/3/limits: joint 'wrist_1' at 0 is outside its limits")
hs_cli_test(bad.dev-zero-config ARGS info --config /dev/zero EXIT 3 STDERR_HAS "/dev/zero: larger than 16 MiB")  # item 15
hs_cli_test(bad.dev-zero-trajectory ARGS speed-limit --config tests/cli/data/slider-speed-limit.json        # item 15
            --trajectory /dev/zero EXIT 3 STDERR_HAS "/dev/zero: line 1: longer than 1 MiB")
hs_cli_test(bad.trajectory-directory ARGS speed-limit --config tests/cli/data/slider-speed-limit.json       # item 17
            --trajectory tests/cli/data EXIT 3 STDERR_HAS "tests/cli/data: is a directory")
hs_cli_test(bad.trajectory-time ARGS speed-limit --config tests/cli/data/slider-speed-limit.json            # item 17
            --trajectory tests/cli/data/traj-bad-time.csv EXIT 3 STDERR_HAS "traj-bad-time.csv: line 3: column t_s: 'abc' is not a finite decimal number")
hs_cli_test(bad.trajectory-hex ARGS speed-limit --config tests/cli/data/slider-speed-limit.json             # item 17
            --trajectory tests/cli/data/traj-hex.csv EXIT 3 STDERR_HAS "traj-hex.csv: line 3: column q_x: '0x10' is not a finite decimal number")
hs_cli_test(speed-limit.trajectory-bom ARGS speed-limit --config tests/cli/data/slider-speed-limit.json     # item 17
            --trajectory tests/cli/data/traj-bom.csv --format csv EXPECTED tests/cli/expected/speed-limit-slider-traj.csv REL 1e-9 ABS 1e-12)
hs_cli_test(bad.deg-overflow ARGS info --config ${R} --set joints.0.limits.upper_deg=1e308 EXIT 3           # item 18
            STDERR_HAS "two-link.json: /joints/0/limits/upper_deg: out of range")
hs_cli_test(impact.sweep-warnings-once ARGS impact --config ${S0} --format csv -o /dev/null               # item 19
            --sweep impact.strategy=rigid --sweep impact.contact.distance=0.3,0.5,0.7
            STDERR_HAS "this warning in 3 of 3 scenarios: 1, 2, 3" STDERR_NOT "scenario 2: the cover")
hs_cli_test(bad.range-mass ARGS info --config ${R} --set links.0.mass=1e-320 EXIT 3 STDERR_NOT "SimTK"     # item 16
            STDERR_HAS "two-link.json: /links/0/mass: must be at least 1e-06 kg")
hs_cli_test(bad.range-length ARGS info --config ${R} --set links.0.shape.length=1e30 EXIT 3               # item 16
            STDERR_HAS "two-link.json: /links/0/shape/length: must be at most 1000 m")
hs_cli_test(bad.range-com ARGS info --config ${R} --set "links.0.com=[1e308,0,0]" EXIT 3 STDERR_NOT "SimTK" # item 16
            STDERR_HAS "two-link.json: /links/0/com/0: must be at most 1000 m")
hs_cli_test(bad.range-qdot ARGS speed-limit --config tests/cli/data/slider-speed-limit.json --set qdot.0=1e308 EXIT 3  # items 16, 17
            STDERR_HAS "slider-speed-limit.json: /qdot/0: must be at most 1000")
hs_cli_test(bad.speed-limit.no-inertia ARGS speed-limit --config tests/cli/data/no-inertia-speed-limit.json EXIT 3  # item 11
            STDERR_HAS "no-inertia.json: /links/1: link 'l2' has no inertia about joint 'j2'")
hs_cli_test(bad.impact-too-stiff ARGS impact --config configs/scenarios/seed001-config2-solid.json                # item 14
            --set robot.joints.0.damping=1e9 EXIT 1 STDERR_HAS "the hit is too stiff to simulate: joint 'j1''s damping")
hs_cli_test(bad.recovery-target-far ARGS recovery-plan --config configs/scenarios/seed000-experiment-recovery.json # item 14
            --set recovery.target.joint.1=1e7 EXIT 3 STDERR_HAS "/recovery/target/joint/1: must be at most 1000 m")
hs_cli_test(bad.recovery-settle-long ARGS recovery-plan --config configs/scenarios/seed000-experiment-recovery.json # item 15
            --set recovery.times_s.settle=1e9 EXIT 3 STDERR_HAS "/recovery/times_s/settle: at most 3600 s per phase")
hs_cli_test(bad.recovery-samples ARGS recovery-plan --config configs/scenarios/seed000-experiment-recovery.json     # item 15
            --set recovery.sample_s=1e-5 EXIT 3 STDERR_HAS "/recovery/sample_s: the run would have")
hs_cli_test(bad.speed-limit.default-point-at-rest ARGS speed-limit --config configs/robots/ur3e.json              # item 17
            EXIT 3 STDERR_HAS "ur3e.json: the tool point (the default speed-limit point) is at rest")
hs_cli_test(bad.passive-select.wrench-huge ARGS passive-select --config configs/scenarios/seed004-passive-select.json  # item 17
            --set passive_select.wrench.0=1.7e308 EXIT 3 STDERR_HAS "/passive_select/wrench/0: must be at most 1e6 N or N m")

# ---- import-urdf (issue 18): the shipped test URDFs; bad ones exit 3 naming the file and the element
hs_cli_test(import-urdf.ur5 ARGS import-urdf tests/data/urdf/ur5_robot.urdf --tip tool0 STDERR_NOT "Error"
            STDERR_HAS "warning: mesh collision geometry is not used (hs-tool reads <box>, <cylinder> and <sphere>) on 'forearm_link', 'shoulder_link'")
hs_cli_test(import-urdf.panda-link8-warns ARGS import-urdf tests/data/urdf/panda.urdf --tip panda_link8
            STDERR_HAS "leaves out links with 0.76 kg")
hs_cli_test(bad.import-urdf-mimic ARGS import-urdf tests/data/urdf/panda.urdf EXIT 3
            STDERR_HAS "panda.urdf: /robot/joint[@name='panda_finger_joint2']/mimic: mimic joints are not supported")
hs_cli_test(bad.import-urdf-tip ARGS import-urdf tests/data/urdf/ur5_robot.urdf --tip nope EXIT 3
            STDERR_HAS "ur5_robot.urdf: /robot/link[@name='nope']: --tip: unknown link 'nope'")
hs_cli_test(bad.import-urdf-missing ARGS import-urdf tests/data/urdf/nope.urdf EXIT 3 STDERR_HAS "nope.urdf: cannot read the URDF file")
hs_cli_test(bad.import-urdf-not-urdf ARGS import-urdf tests/cli/data/two-link.json EXIT 3 STDERR_HAS "two-link.json: invalid URDF"
            STDERR_NOT "urdf_parser/src" "at line")

# ---- robot overlays on a URDF (issue 18): the round trip, the shipped scenarios, --set, errors
hs_cli_script(urdf-overlay.info-equals-import run_urdf_roundtrip.cmake)
hs_cli_test(urdf-overlay.ur5-impact ARGS impact --config configs/scenarios/ur5-impact.json STDERR_NOT "error")
hs_cli_test(urdf-overlay.panda-impact ARGS impact --config configs/scenarios/panda-impact.json STDERR_NOT "error")
hs_cli_test(urdf-overlay.ur5-speed-limit ARGS speed-limit --config configs/scenarios/ur5-speed-limit.json STDERR_NOT "error")
hs_cli_test(urdf-overlay.panda-speed-limit ARGS speed-limit --config configs/scenarios/panda-speed-limit.json STDERR_NOT "error"
            STDERR_HAS "warning: configs/robots/panda.json: the chain 'panda_link0' -> 'panda_hand_tcp' leaves out links with 0.03 kg")
hs_cli_test(urdf-overlay.set-mode ARGS impact --config configs/scenarios/ur5-impact.json --set robot.joints.wrist_1_joint.mode=passive
            STDERR_NOT "error")
hs_cli_test(bad.urdf-overlay.joint-name ARGS info --config configs/robots/ur5.json --set joints.elbow_jiont.mode=passive EXIT 3
            STDERR_HAS "ur5.json: /joints/elbow_jiont: " "did you mean 'elbow_joint'")
hs_cli_test(bad.urdf-overlay.mode ARGS speed-limit --config configs/scenarios/panda-speed-limit.json
            --set robot.joints.panda_joint2.mode=hybird EXIT 3 STDERR_HAS "panda.json: /joints/panda_joint2/mode: " "hybrid")

# ---- assess (issue 19) ----
# The values here are known without the program: the CSV's row count (951 rows, scripts/gen_pick_place.py),
# the ten regions with a transient limit (ISO/TS 15066 Table A.2), the default spacing; the physics is
# checked against closed forms in tests/unit/test_assess.cpp.
hs_cli_test(assess.ur3e.json ARGS assess --config configs/scenarios/ur3e-assess.json --trajectory configs/scenarios/ur3e-pick-place.csv
            EXPECTED tests/cli/expected/assess-ur3e.json STDERR_HAS "exceeds ISO/TS 15066's transient limits")
hs_cli_test(assess.ur3e.check ARGS assess --config configs/scenarios/ur3e-assess.json --trajectory configs/scenarios/ur3e-pick-place.csv
            --check EXIT 4 STDERR_HAS "speed_scale_factor")
hs_cli_test(assess.ur3e.csv ARGS assess --config configs/scenarios/ur3e-assess.json --trajectory configs/scenarios/ur3e-pick-place.csv
            --format csv)
hs_cli_test(assess.single-state ARGS assess --config configs/scenarios/ur3e-assess.json --check)
hs_cli_test(assess.no-shape-warning ARGS assess --config configs/scenarios/panda-speed-limit.json
            STDERR_HAS "has no shape" "unsafe side")
hs_cli_same(assess.same-bytes ARGS1 assess --config configs/scenarios/ur3e-assess.json --trajectory configs/scenarios/ur3e-pick-place.csv
            ARGS2 assess --config configs/scenarios/ur3e-assess.json --trajectory configs/scenarios/ur3e-pick-place.csv --set assess.spacing_m=0.05)
hs_cli_test(bad.assess.unknown-link ARGS assess --config configs/scenarios/ur3e-assess.json --set assess.exclude_links.0=link9
            EXIT 3 STDERR_HAS "ur3e-assess.json: /assess/exclude_links/0: unknown link 'link9'")
hs_cli_test(bad.assess.normal-link ARGS assess --config configs/scenarios/ur3e-assess.json --set assess.normal_world.link9=[0,0,1]
            EXIT 3 STDERR_HAS "ur3e-assess.json: /assess/normal_world/link9: unknown link 'link9'")
hs_cli_test(bad.assess.unknown-region ARGS assess --config configs/scenarios/ur3e-assess.json --set assess.regions.0=chst
            EXIT 3 STDERR_HAS "ur3e-assess.json: /assess/regions/0: unknown body region 'chst'")
hs_cli_test(bad.assess.skull ARGS assess --config configs/scenarios/ur3e-assess.json --set assess.regions.0=skull-forehead
            EXIT 3 STDERR_HAS "ur3e-assess.json: /assess/regions/0: no transient contact is permitted on the skull/forehead")
hs_cli_test(bad.assess.spacing ARGS assess --config configs/scenarios/ur3e-assess.json --set assess.spacing_m=0
            EXIT 3 STDERR_HAS "ur3e-assess.json: /assess/spacing_m: must be > 0 (got 0)")
hs_cli_test(bad.assess.trajectory-column ARGS assess --config configs/scenarios/ur3e-assess.json
            --trajectory tests/cli/data/assess-bad-columns.csv
            EXIT 3 STDERR_HAS "assess-bad-columns.csv: line 1: unknown column 'q_wristt_3'")
hs_cli_test(bad.assess.trajectory-time ARGS assess --config configs/scenarios/ur3e-assess.json
            --trajectory tests/cli/data/assess-same-time.csv
            EXIT 3 STDERR_HAS "assess-same-time.csv: line 3: t_s must increase")
# The 2R arm of unit Assess.HandCheckOneSampleOnePointOneRegion; the expected numbers are the closed
# form M(q), J(q), m_R = 1/(u^T J M^-1 J^T u), mu, v_max = F/sqrt(mu k) evaluated in NumPy (docs/validation.md).
hs_cli_test(assess.2r.hand-check ARGS assess --config tests/cli/data/assess-2r.json
            EXPECTED tests/cli/expected/assess-2r.json REL 1e-9 ABS 1e-12)

# ---- issue 21, seed 002 (impedance) ----
# the end stops (eq. 17) and the singularity potential (eq. 11-13) at the main level: passive, j2 held short of its limit
hs_cli_test(impedance.seed002.potentials ARGS impedance --config tests/cli/data/impedance-two-link-potentials.json
            EXPECTED tests/cli/expected/impedance-two-link-potentials.json REL 0 ABS 1e-6)
hs_cli_test(bad.impedance.end-stops.activation ARGS impedance --config tests/cli/data/impedance-two-link-potentials.json
            --set impedance.end_stops.activation_rad=0 EXIT 3 STDERR_HAS "/impedance/end_stops/activation_rad: must be > 0")
hs_cli_test(bad.impedance.singularity.space ARGS impedance --config tests/cli/data/impedance-two-link-potentials.json
            --set impedance.singularity_avoidance.space=top EXIT 3 STDERR_HAS "/impedance/singularity_avoidance/space")
hs_cli_test(bad.impedance.collision.link ARGS impedance --config tests/cli/data/impedance-two-link.json
            --set "impedance.collision_avoidance={\"pairs\": [{\"a\": {\"link\": \"l3\"}, \"b\": {\"point\": [1, 0, 0]}}]}" EXIT 3
            STDERR_HAS "/impedance/collision_avoidance/pairs/0/a/link")
# a point pair in contact at the start is an input error at its path (review 002 #9)
hs_cli_test(bad.impedance.collision.contact ARGS impedance --config tests/cli/data/impedance-two-link.json
            --set "impedance.collision_avoidance={\"pairs\": [{\"a\": {\"link\": \"l2\", \"xyz\": [0.6, 0, 0]}, \"b\": {\"link\": \"l1\", \"xyz\": [0.8, 0, 0]}}], \"radius_m\": 0.7}"
            EXIT 3 STDERR_HAS "/impedance/collision_avoidance/pairs/0: this point pair")
# seed 002's two TCPs (eq. 4, 7) are not built: a second point is refused, naming its path
hs_cli_test(bad.impedance.second-tcp ARGS impedance --config tests/cli/data/impedance-two-link.json
            --set "impedance.point=[{\"link\": \"l2\"}, {\"link\": \"l2\"}]" EXIT 3 STDERR_HAS "/impedance/point/1: a second TCP")
# ---- end of seed 002 ----


# ---- issue 21, seed 003 (manipulability, admittance) ----
hs_cli_test(manipulability.seed003.table4 ARGS manipulability --config configs/scenarios/ur3e-scout-optimize.json --optimize
            EXPECTED tests/cli/expected/manipulability-seed003-table4.json REL 0 ABS 1e-3
            STDERR_HAS "hs-tool: warning: F1 (det(J J^T), seed 003 eq. 29) fell by")
hs_cli_test(manipulability.seed003.no-f1-warning ARGS manipulability --config configs/scenarios/ur3e-scout-optimize.json --optimize
            --iterations 50 --set manipulability.weights=[1,0,0] STDERR_NOT "warning: F1")
hs_cli_test(admittance.seed003.assisted-walk ARGS admittance --config configs/scenarios/ur3e-scout-assisted-walk.json
            EXPECTED tests/cli/expected/admittance-seed003-assisted-walk.json REL 0 ABS 1e-4)
hs_cli_test(bad.admittance.split-fixed-base ARGS admittance --config configs/scenarios/ur3e-scout-admittance.json
            --set admittance.velocity_split=true --set robot=../robots/ur3e.json EXIT 3
            STDERR_HAS "/admittance/velocity_split: the split of seed 003 eq. 47-48 needs a diff-drive base")
hs_cli_test(admittance.seed003.split-limit-warning ARGS admittance --config configs/scenarios/ur3e-scout-assisted-walk.json --method I
            --set robot.base.limits.yaw_rate_rad_per_s=0.1 STDERR_HAS "hs-tool: warning: admittance method I: the platform's yaw rate reaches")
hs_cli_test(admittance.seed003.split-limit-check ARGS admittance --config configs/scenarios/ur3e-scout-assisted-walk.json --method I
            --set robot.base.limits.yaw_rate_rad_per_s=0.1 --check EXIT 4)
hs_cli_test(admittance.seed003.split-check-within ARGS admittance --config configs/scenarios/ur3e-scout-assisted-walk.json --method I
            --check)
# ---- end of seed 003 ----


# ---- issue 21, seed 004 (passive-select) ----
hs_cli_test(passive-select.sweep.grid.csv ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --grid j2_deg=-180:180:45 --format csv)
hs_cli_test(passive-select.sweep.path.json ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --path-from-deg 60,-60,-60 --path-to-deg 0,0,0 --steps 5)
hs_cli_test(passive-select.online.json ARGS passive-select --config configs/scenarios/seed004-online.json --online
            --set passive_select.online.step_s=0.002)
hs_cli_test(bad.passive-select.grid-joint ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --grid j9_deg=0:10:5 EXIT 3 STDERR_HAS "--grid: unknown joint 'j9'")
hs_cli_test(bad.passive-select.series ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --series t.csv EXIT 3 STDERR_HAS "--series: the time series is --online's")
hs_cli_test(bad.passive-select.online-gain ARGS passive-select --config configs/scenarios/seed004-online.json --online
            --set passive_select.online.kp=-1 EXIT 3 STDERR_HAS "/passive_select/online/kp: must be within 0 ... 1e+08")
hs_cli_test(bad.passive-select.online-fixed-base ARGS passive-select --config configs/scenarios/seed000-passive-select.json --online
            EXIT 3 STDERR_HAS "seed000-planar3-fixed.json: /base/type: the online selection (--online, seed 004 sec. 4.2) needs a free-floating base")
# review 004 items 3, 6-10
hs_cli_test(bad.passive-select.online-step ARGS passive-select --config configs/scenarios/seed004-online.json --online
            --set passive_select.online.kd=5000 EXIT 3 STDERR_HAS "/passive_select/online/step_s: too large for the RK4 integration")
hs_cli_test(bad.passive-select.grid-nan ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --grid j2_deg=nan EXIT 3 STDERR_HAS "--grid j2_deg: expected finite numbers, got 'nan'")
hs_cli_test(bad.passive-select.grid-twice ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --grid j2_deg=0:10:5 --grid j2=0,1 EXIT 3 STDERR_HAS "joint 'j2' is gridded twice")
hs_cli_test(bad.passive-select.grid-step ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --grid j2_deg=0:10:0 EXIT 3 STDERR_HAS "--grid j2_deg: STEP must be > 0")
hs_cli_test(bad.passive-select.grid-and-path ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --grid j2_deg=0:10:5 --path-from-deg 0,0,0 EXIT 2 STDERR_HAS "--grid excludes --path-from-deg")
hs_cli_test(bad.passive-select.sweep-wrench ARGS passive-select --config configs/scenarios/seed004-passive-select.json
            --grid j2_deg=0:10:5 --wrench 0,1,0,0,0,0 EXIT 2 STDERR_HAS "--wrench excludes --grid")
hs_cli_test(bad.passive-select.online-csv ARGS passive-select --config configs/scenarios/seed004-online.json --online --format csv
            EXIT 2 STDERR_HAS "--format csv: --online writes JSON")
hs_cli_test(bad.passive-select.online-wrench ARGS passive-select --config configs/scenarios/seed004-online.json --online
            --wrench 0,1,0,0,0,0 EXIT 2 STDERR_HAS "--wrench excludes --online")
hs_cli_test(bad.passive-select.check-no-online ARGS passive-select --config configs/scenarios/seed004-online.json --check
            EXIT 2 STDERR_HAS "--check: exits 4")
# ---- end of seed 004 ----
# ---- issue 22, parse once per sweep and --points
# parse once: the same bytes as the full per-point parse (HSTOOL_SWEEP_FULL_PARSE=1), rows, errors, --points
hs_cli_script(sweep.parse-once-same-bytes run_parse_once.cmake)
# --points lists seed000-sec42-sweep's nine scenarios in its grid order: its expected rows (seed 000 sec. 4.2)
hs_cli_test(impact.points.sec42 ARGS impact --config ${S000} --format csv --points tests/cli/data/impact-points-sec42.csv --jobs 2
            EXPECTED tests/cli/expected/seed000-sec42-sweep.csv REL 2e-3 ABS 1e-6)
hs_cli_test(bad.impact.points-and-sweep ARGS impact --config ${S000} --points tests/cli/data/impact-points-sec42.csv
            --sweep impact.human.mass=50,60 EXIT 2 STDERR_HAS "--sweep excludes --points")
hs_cli_test(bad.impact.points-short ARGS impact --config ${S000} --points tests/cli/bad/impact-points-short.csv
            EXIT 3 STDERR_HAS "impact-points-short.csv:3: no value for impact.human.speed")
hs_cli_test(bad.impact.points-long ARGS impact --config ${S000} --points tests/cli/bad/impact-points-long.csv
            EXIT 3 STDERR_HAS "impact-points-long.csv:3: 3 values, the header names 2 keys")
hs_cli_test(bad.impact.points-empty ARGS impact --config ${S000} --points tests/cli/bad/impact-points-empty.csv
            EXIT 3 STDERR_HAS "impact-points-empty.csv:3: empty value for impact.human.mass")
hs_cli_test(bad.impact.points-word ARGS impact --config ${S000} --points tests/cli/bad/impact-points-word.csv --format csv
            EXIT 3 STDERR_HAS "/impact/human/speed: expected a number"
            "(tests/cli/bad/impact-points-word.csv:3: impact.human.mass=60, impact.human.speed=fast)")
hs_cli_test(bad.impact.points-set ARGS impact --config ${S000} --points tests/cli/data/impact-points-sec42.csv
            --set impact.strategy=rigid EXIT 3 STDERR_HAS "--set impact.strategy: this key is also a column of --points")
hs_cli_test(bad.impact.points-missing ARGS impact --config ${S000} --points tests/cli/data/no-such-points.csv
            EXIT 3 STDERR_HAS "no-such-points.csv")
# review of issue 22 (sweep, finding 5): an empty file name is a usage error, not the base scenario
hs_cli_test(bad.impact.points-empty-name ARGS impact --config ${S000} --points=
            EXIT 2 STDERR_HAS "--points: ")
