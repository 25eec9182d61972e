# Smoke tests: every shipped experiment file and every command-line example runs as a ctest and its printed output
# is checked (SimGrid's habit: every example is also a test), and every plot script draws from a generated summary.
#
# This file has two modes. Included from tests/CMakeLists.txt it registers the tests; run as
# `cmake -DMODE=... -P smoke.cmake` it is the checker one test runs.

if(CMAKE_SCRIPT_MODE_FILE)
  # ---- checker mode. ARGS is a |-separated argument list (ctest would split a ;-list).
  string(REPLACE "|" ";" args "${ARGS}")
  execute_process(COMMAND ${BRICKYARD} ${args} OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0 AND err MATCHES "expected an existing trace file")
    message(STATUS "skipped: the trace this experiment replays is not there (${err})")
    return()
  endif()
  if(NOT rc EQUAL 0 AND err MATCHES "simgrid needs a build that found SimGrid")
    message(STATUS "skipped: SimGrid, this experiment's reference, is not in this build (${err})")
    return()
  endif()
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "brickyard ${args} exited with ${rc}:\n${err}")
  endif()
  # --json prints one compact document and a newline: exactly one line on stdout.
  string(REGEX MATCHALL "\n" newlines "${out}")
  list(LENGTH newlines lines)
  if(NOT lines EQUAL 1)
    message(FATAL_ERROR "expected one line (one JSON document) on stdout, got ${lines}:\n${out}")
  endif()
  string(JSON type ERROR_VARIABLE json_error TYPE "${out}")
  if(json_error OR NOT type STREQUAL "OBJECT")
    message(FATAL_ERROR "expected a JSON object on stdout, got (${json_error}):\n${out}")
  endif()

  if(MODE STREQUAL "mpi")
    # The same run under mpirun with several ranks: the same summary, wall times aside.
    string(REPLACE "|" ";" launcher "${LAUNCHER}")
    execute_process(COMMAND ${launcher} ${BRICKYARD} ${args} OUTPUT_VARIABLE mpi_out ERROR_VARIABLE mpi_err
                    RESULT_VARIABLE mpi_rc)
    if(NOT mpi_rc EQUAL 0)
      message(FATAL_ERROR "${launcher} brickyard ${args} exited with ${mpi_rc}:\n${mpi_err}")
    endif()
    string(JSON points LENGTH "${out}" points)
    string(JSON mpi_points LENGTH "${mpi_out}" points)
    if(NOT points EQUAL mpi_points OR points EQUAL 0)
      message(FATAL_ERROR "one process gave ${points} points, ${launcher} gave ${mpi_points}")
    endif()
    math(EXPR last "${points} - 1")
    foreach(i RANGE ${last})
      foreach(path "index" "params" "effects" "metrics|mean_max_render_ms" "metrics|mean_min_render_ms"
                   "metrics|mean_frame_ms" "metrics|redundancy" "metrics|jobs_per_frame" "metrics|frames"
                   "metrics|events" "listing2")
        string(REPLACE "|" ";" keys "${path}")
        string(JSON a GET "${out}" points ${i} ${keys})
        string(JSON b GET "${mpi_out}" points ${i} ${keys})
        if(NOT a STREQUAL b)
          message(FATAL_ERROR "point ${i}: ${path} is ${a} in one process but ${b} under ${launcher}")
        endif()
      endforeach()
    endforeach()
    message(STATUS "ok: ${points} points identical under ${launcher}")
    return()
  endif()

  if(MODE STREQUAL "run")
    string(JSON points LENGTH "${out}" points)
    if(POINTS STREQUAL "any")
      if(points EQUAL 0)
        message(FATAL_ERROR "expected at least one point, got none")
      endif()
    elseif(NOT points EQUAL POINTS)
      message(FATAL_ERROR "expected ${POINTS} points, got ${points}")
    endif()
    math(EXPR last "${points} - 1")
    foreach(i RANGE ${last})
      foreach(metric mean_max_render_ms mean_min_render_ms mean_frame_ms redundancy jobs_per_frame frame_schedule_ms
                     frame_render_ms frame_upload_wait_ms frame_transfer_ms frame_composite_ms frame_broadcast_ms
                     bytes_moved_per_frame frames events sim_wall_s)
        # nlohmann/json writes NaN and infinity as null: a finite metric is a NUMBER.
        string(JSON t TYPE "${out}" points ${i} metrics ${metric})
        if(NOT t STREQUAL "NUMBER")
          string(JSON p GET "${out}" points ${i} params)
          message(FATAL_ERROR "point ${i} (${p}): ${metric} is ${t}, expected a finite number")
        endif()
      endforeach()
      string(JSON frames GET "${out}" points ${i} metrics frames)
      if(NOT frames EQUAL FRAMES)
        message(FATAL_ERROR "point ${i}: expected ${FRAMES} frames, got ${frames}")
      endif()
    endforeach()
    if(COMPARE)
      string(JSON cells GET "${out}" comparison cells_compared)
      if(NOT cells EQUAL COMPARE)
        message(FATAL_ERROR "expected the Table 1 comparison over ${COMPARE} cells, got ${cells}")
      endif()
      string(JSON error_type TYPE "${out}" comparison mean_relative_error_of_ratios)
      if(NOT error_type STREQUAL "NUMBER")
        message(FATAL_ERROR "the Table 1 comparison has no mean relative error")
      endif()
    endif()
    if(OUT)
      foreach(file summary.json frames.csv config.json)
        if(NOT EXISTS "${OUT}/${file}")
          message(FATAL_ERROR "--out ${OUT} has no ${file}")
        endif()
      endforeach()
    endif()
  else()
    # A core subcommand: the documented keys are there.
    string(REPLACE "|" ";" keys "${KEYS}")
    foreach(key ${keys})
      string(JSON t ERROR_VARIABLE missing TYPE "${out}" ${key})
      if(missing)
        message(FATAL_ERROR "expected the key ${key} in:\n${out}")
      endif()
    endforeach()
  endif()
  message(STATUS "ok: brickyard ${args}")
  return()
endif()

# ---- registration mode
if(NOT TARGET brickyard)
  return()
endif()
# The CLI tests of brickyard_experiments_tests run the binary.
if(TARGET brickyard_experiments_tests)
  add_dependencies(brickyard_experiments_tests brickyard)
endif()

set(_smoke_out ${PROJECT_BINARY_DIR}/smoke)

# brickyard_smoke_run(NAME FILE POINTS FRAMES [COMPARE cells] [ARGS a|b|c])
function(brickyard_smoke_run name file points frames)
  cmake_parse_arguments(S "" "COMPARE;ARGS" "" ${ARGN})
  set(out ${_smoke_out}/${name})
  set(args "run|${PROJECT_SOURCE_DIR}/experiments/${file}|--frames|${frames}|--json|--out|${out}|--force")
  if(S_ARGS)
    string(APPEND args "|${S_ARGS}")
  endif()
  add_test(NAME smoke.${name}
           COMMAND ${CMAKE_COMMAND} -DMODE=run -DBRICKYARD=$<TARGET_FILE:brickyard> "-DARGS=${args}"
                   -DPOINTS=${points} -DFRAMES=${frames} -DCOMPARE=${S_COMPARE} -DOUT=${out}
                   -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(smoke.${name} PROPERTIES LABELS smoke FIXTURES_SETUP smoke_${name} TIMEOUT 300)
endfunction()

brickyard_smoke_run(table1 table1.json 12 20 COMPARE 10)
brickyard_smoke_run(scaling scaling.json 6 20)
brickyard_smoke_run(variants variants.json 24 20)
brickyard_smoke_run(bricksize bricksize.json 10 10)
brickyard_smoke_run(hetero hetero.json 4 20)
brickyard_smoke_run(network network.json 6 20)
brickyard_smoke_run(scale scale.json 2 2)
brickyard_smoke_run(baselines baselines.json 64 5 ARGS --trace-frame|2)

# The README's "size your cluster" command without a file, cut short: devices × brick size × two camera seeds.
set(_sizing_args "run|--set|cluster.devices=2:3|--set|scene.brick_size=256,352|--set|cluster.memory_mib=2048|--set|camera.seed=1,2|--pivot|cluster.devices,scene.brick_size|--frames|3|--json|--out|${_smoke_out}/sizing|--force")
add_test(NAME smoke.sizing
         COMMAND ${CMAKE_COMMAND} -DMODE=run -DBRICKYARD=$<TARGET_FILE:brickyard> "-DARGS=${_sizing_args}" -DPOINTS=8
                 -DFRAMES=3 -DOUT=${_smoke_out}/sizing -P ${CMAKE_CURRENT_LIST_FILE})
set_tests_properties(smoke.sizing PROPERTIES LABELS smoke FIXTURES_SETUP smoke_sizing TIMEOUT 300)
# A 2 x 2 corner of the regime map and one curve, on two camera seeds each, for plot/regime.py (the checker parses
# the summary once per value it reads, so the whole map's 288 points would take minutes).
brickyard_smoke_run(regime regime.json 48 3
                    ARGS "--seeds|2|--set|camera.max_distance=1.2,2.0|--set|scene.fov_deg=30,45")
brickyard_smoke_run(regime_gamma regime.json 36 3
                    ARGS "--seeds|2|--set|camera.max_distance=2|--set|scene.fov_deg=30|--set|costs.gamma=0,0.2,0.4")

# Any other experiment file (e.g. the trace replays of the GPU issue) runs too, its points not counted; one whose
# trace is not committed yet is skipped, saying so.
file(GLOB _experiment_files CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/experiments/*.json)
foreach(path ${_experiment_files})
  get_filename_component(name ${path} NAME_WE)
  if(TEST smoke.${name})
    continue()
  endif()
  brickyard_smoke_run(${name} ${name}.json any 5)
  set_tests_properties(smoke.${name} PROPERTIES SKIP_REGULAR_EXPRESSION "skipped: the trace|skipped: SimGrid")
endforeach()

# The command-line examples of the README.
function(brickyard_smoke_command name args keys)
  add_test(NAME smoke.${name}
           COMMAND ${CMAKE_COMMAND} -DMODE=command -DBRICKYARD=$<TARGET_FILE:brickyard> "-DARGS=${args}"
                   "-DKEYS=${keys}" -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(smoke.${name} PROPERTIES LABELS smoke TIMEOUT 60)
endfunction()

brickyard_smoke_command(distribute
  "distribute|--volume|1024|--brick-size|352|--devices|8|--memory-mib|1024|--json" "grid|bricks|devices|quality|redundancy")
brickyard_smoke_command(schedule
  "schedule|--input|${PROJECT_SOURCE_DIR}/experiments/examples/jobs.json|--scheduler|improved|--json"
  "assignment|loads|makespan|lower_bound")
brickyard_smoke_command(camera-path "camera-path|--frames|100|--seed|3|--volume|1024|--json" "frames")
brickyard_smoke_command(step-error
  "step-error|--volume|32|--brick-size|16|--image|24|--max-distance|1.5|--steps|1,2|--json" "steps|volume_source")

# MPI: the sweep shared by 2 ranks gives the one-process summary.
if(MPI_CXX_FOUND AND MPIEXEC_EXECUTABLE)
  add_test(NAME smoke.mpi
           COMMAND ${CMAKE_COMMAND} -DMODE=mpi -DBRICKYARD=$<TARGET_FILE:brickyard>
                   "-DARGS=run|${PROJECT_SOURCE_DIR}/experiments/scaling.json|--frames|10|--threads|1|--json"
                   "-DLAUNCHER=${MPIEXEC_EXECUTABLE}|${MPIEXEC_NUMPROC_FLAG}|2|--oversubscribe"
                   -P ${CMAKE_CURRENT_LIST_FILE})
  set_tests_properties(smoke.mpi PROPERTIES LABELS "smoke;mpi" TIMEOUT 300
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  # An error on one rank ends the job with exit 2 rather than a hang.
  add_test(NAME smoke.mpi_failure
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/mpi_failure_smoke.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:brickyard>)
  set_tests_properties(smoke.mpi_failure PROPERTIES LABELS "smoke;mpi" TIMEOUT 200
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  # brickyard render: the real distributed render on 2 and 3 CPU ranks, its prediction, its image, its faults.
  find_program(_render_python3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  add_test(NAME smoke.render_mpi
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/render_smoke.sh ${MPIEXEC_EXECUTABLE} $<TARGET_FILE:brickyard>
                   ${PROJECT_SOURCE_DIR}/experiments/render-small.json ${_render_python3})
  set_tests_properties(smoke.render_mpi PROPERTIES LABELS "smoke;mpi" TIMEOUT 600
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  # experiments/render-validation.sh, which makes experiments/README.md's table of prediction against measurement.
  add_test(NAME smoke.render_validation
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/render_validation_smoke.sh ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:brickyard>)
  set_tests_properties(smoke.render_validation PROPERTIES LABELS "smoke;mpi" TIMEOUT 200
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  # gpu/device-render.sh (brickyard render on the GPU machine with a carried Open MPI), with a stand-in Open MPI.
  add_test(NAME smoke.device_render
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/device_render_smoke.sh ${PROJECT_SOURCE_DIR} ${MPIEXEC_EXECUTABLE}
                   $<TARGET_FILE:brickyard>)
  set_tests_properties(smoke.device_render PROPERTIES LABELS "smoke;mpi" TIMEOUT 200
                       ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
endif()

# Plots: each script draws from the summary a smoke test wrote. Skipped (exit 77) without python3 + matplotlib.
find_program(BRICKYARD_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT BRICKYARD_PYTHON3)
  find_program(BRICKYARD_PYTHON3 NAMES python3)
endif()
foreach(plot fig9:scaling fig10:variants table1:table1 pareto:fidelity)
  string(REPLACE ":" ";" pair ${plot})
  list(GET pair 0 script)
  list(GET pair 1 source)
  if(BRICKYARD_PYTHON3)
    # pareto.py reads the results directory, the others its summary.json.
    set(input ${_smoke_out}/${source}/summary.json)
    if(script STREQUAL "pareto")
      set(input ${_smoke_out}/${source})
    endif()
    add_test(NAME plot.${script}
             COMMAND ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR}/plot/${script}.py ${input}
                     -o ${_smoke_out}/plot-${script}.png)
  else()
    add_test(NAME plot.${script} COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
  endif()
  set_tests_properties(plot.${script} PROPERTIES LABELS plot FIXTURES_REQUIRED smoke_${source} SKIP_RETURN_CODE 77
                                                 TIMEOUT 120)
endforeach()

# plot/all.py on the baselines results and on a hand-made summary with camera seeds; brickyard run --plot.
if(BRICKYARD_PYTHON3)
  add_test(NAME plot.all COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/plot_all_smoke.sh $<TARGET_FILE:brickyard>
                                 ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR} ${_smoke_out}/baselines
                                 ${_smoke_out}/table1 ${_smoke_out}/plot-all)
else()
  add_test(NAME plot.all COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
endif()
set_tests_properties(plot.all PROPERTIES LABELS plot FIXTURES_REQUIRED "smoke_baselines;smoke_table1" SKIP_RETURN_CODE 77
                                         TIMEOUT 200)
# plot/sweep.py on the sizing sweep (a band over the two camera seeds), and fig9.py on a sweep of two keys.
foreach(plot "sweep:--x|cluster.devices|--group|scene.brick_size" "fig9:")
  string(REPLACE ":" ";" pair "${plot}")
  list(GET pair 0 script)
  list(GET pair 1 extra)
  string(REPLACE "|" ";" extra "${extra}")
  if(BRICKYARD_PYTHON3)
    add_test(NAME plot.${script}_sizing
             COMMAND ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR}/plot/${script}.py ${_smoke_out}/sizing/summary.json ${extra}
                     -o ${_smoke_out}/plot-${script}-sizing.png)
  else()
    add_test(NAME plot.${script}_sizing COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
  endif()
  set_tests_properties(plot.${script}_sizing PROPERTIES LABELS plot FIXTURES_REQUIRED smoke_sizing
                                                        SKIP_RETURN_CODE 77 TIMEOUT 120)
endforeach()

# Each plot script's one-line errors on a missing or malformed file.
if(BRICKYARD_PYTHON3)
  add_test(NAME plot.errors
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/plot_errors_smoke.sh ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME plot.errors COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
endif()
set_tests_properties(plot.errors PROPERTIES LABELS plot SKIP_RETURN_CODE 77 TIMEOUT 120)
# The regime plots: a map from the regime smoke run, curves from the one-key run, into a folder.
if(BRICKYARD_PYTHON3)
  add_test(NAME plot.regime
           COMMAND ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR}/plot/regime.py ${_smoke_out}/regime/summary.json
                   ${_smoke_out}/regime_gamma/summary.json -o ${_smoke_out}/plot-regime)
else()
  add_test(NAME plot.regime COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
endif()
set_tests_properties(plot.regime PROPERTIES LABELS plot FIXTURES_REQUIRED "smoke_regime;smoke_regime_gamma"
                                            SKIP_RETURN_CODE 77 TIMEOUT 120)
# The ray step's price: step-error's result file drawn by plot/step_error.py.
if(BRICKYARD_PYTHON3)
  add_test(NAME plot.step_error
           COMMAND sh -c "mkdir -p $1 && $0 step-error --volume 32 --brick-size 16 --image 24 --max-distance 1.5 --steps 1,2 --out $1/step-error.json --force && $2 $3/plot/step_error.py $1/step-error.json -o $1/plot-step_error.png"
                   $<TARGET_FILE:brickyard> ${_smoke_out} ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME plot.step_error COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
endif()
set_tests_properties(plot.step_error PROPERTIES LABELS plot SKIP_RETURN_CODE 77 TIMEOUT 120)

# Fig. 8 from the committed trace, its statistics checked against `brickyard calibrate`'s.
if(BRICKYARD_PYTHON3)
  add_test(NAME plot.fig8 COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/fig8_check.sh $<TARGET_FILE:brickyard>
                                  ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR} ${_smoke_out}/plot-fig8.png)
else()
  add_test(NAME plot.fig8 COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
endif()
set_tests_properties(plot.fig8 PROPERTIES LABELS plot SKIP_RETURN_CODE 77 TIMEOUT 120)

# brickyard trace-stats on the committed trace, checked against numpy.
if(BRICKYARD_PYTHON3)
  add_test(NAME smoke.trace_stats COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/trace_stats_check.sh $<TARGET_FILE:brickyard>
                                          ${BRICKYARD_PYTHON3} ${PROJECT_SOURCE_DIR})
else()
  add_test(NAME smoke.trace_stats COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
endif()
set_tests_properties(smoke.trace_stats PROPERTIES LABELS smoke SKIP_RETURN_CODE 77 TIMEOUT 120)

# The GPU half's commands (trace, calibrate, render-frame, and a trace replayed by run) on the CPU reference backend.
add_test(NAME smoke.gpu_commands_cpu COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/gpu_commands_smoke.sh $<TARGET_FILE:brickyard>)
set_tests_properties(smoke.gpu_commands_cpu PROPERTIES LABELS smoke TIMEOUT 120)
# gpu/device-compare.sh (the GPU machine's comparison of builds) with stand-in binaries.
if(BRICKYARD_PYTHON3)
  add_test(NAME smoke.device_compare
           COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/device_compare_smoke.sh ${PROJECT_SOURCE_DIR} ${BRICKYARD_PYTHON3})
  set_tests_properties(smoke.device_compare PROPERTIES LABELS smoke TIMEOUT 60)
  # gpu/device-run.sh (the GPU machine's tests, benchmark and captures) with stand-in binaries.
  add_test(NAME smoke.device_run COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/device_run_smoke.sh ${PROJECT_SOURCE_DIR}
                                         ${BRICKYARD_PYTHON3})
  set_tests_properties(smoke.device_run PROPERTIES LABELS smoke TIMEOUT 60)
endif()
# gpu/ptx-loop.sh (PTX instructions per sample of the march loops, registers; compiles raycaster.cu for two builds).
if(BRICKYARD_CUDA AND BRICKYARD_PYTHON3)
  add_test(NAME smoke.ptx_loop COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/ptx_loop_smoke.sh ${PROJECT_SOURCE_DIR}
                                       ${CMAKE_CUDA_COMPILER} ${BRICKYARD_PYTHON3})
  set_tests_properties(smoke.ptx_loop PROPERTIES LABELS smoke TIMEOUT 300)
endif()
add_test(NAME smoke.line_model COMMAND bash ${CMAKE_CURRENT_LIST_DIR}/line_model_smoke.sh $<TARGET_FILE:brickyard_line_model>)
set_tests_properties(smoke.line_model PROPERTIES LABELS smoke TIMEOUT 120)

# The Markdown files: every relative link resolves, every documented `brickyard run experiments/...` command runs.
if(BRICKYARD_PYTHON3)
  add_test(NAME docs.check COMMAND ${BRICKYARD_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/docs_check.py ${PROJECT_SOURCE_DIR}
                                   $<TARGET_FILE:brickyard>)
else()
  add_test(NAME docs.check COMMAND sh -c "echo 'skipped: python3 not found'; exit 77")
endif()
set_tests_properties(docs.check PROPERTIES LABELS smoke SKIP_RETURN_CODE 77 TIMEOUT 600)
