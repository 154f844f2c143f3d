# Smoke tests of the paper's experiment scripts (scripts/paper/*.sh) on the built tools, at reduced size:
# each runs one script into the build tree and checks the qualitative claims of its results.json
# (check_rest.py); paper.report assembles a report from those outputs (scripts/paper/report.py). Label
# "paper"; needs /usr/bin/python3 with h5py and matplotlib (scripts/install-deps.sh).
set(paper_env MANIP_BIN=${PROJECT_BINARY_DIR}/tools)
set(paper_out ${CMAKE_CURRENT_BINARY_DIR}/out)

# paper_smoke(NAME STEPS [CHECK]): scripts/paper/NAME.sh with STEPS control steps (0: the script's
# default), its claims checked by CHECK (default check_rest.py).
function(paper_smoke name steps)
  set(check check_rest.py)
  if(ARGC GREATER 2)
    set(check ${ARGV2})
  endif()
  set(env ${paper_env})
  if(steps GREATER 0)
    list(APPEND env STEPS=${steps})
  endif()
  add_test(NAME paper.${name}
    COMMAND ${CMAKE_COMMAND} -E env ${env}
            bash ${CMAKE_CURRENT_SOURCE_DIR}/smoke.sh ${PROJECT_SOURCE_DIR}/scripts/paper/${name}.sh
            ${paper_out}/${name} ${CMAKE_CURRENT_SOURCE_DIR}/${check})
  set_tests_properties(paper.${name} PROPERTIES LABELS paper TIMEOUT 120 FIXTURES_SETUP paper_outputs)
endfunction()

paper_smoke(first_task 0 check_track.py)
paper_smoke(tracking_comp 300 check_track.py)
paper_smoke(cost_comp 500 check_track.py)
paper_smoke(task_with_precision 0 check_track.py)
paper_smoke(weighted_manipulability 40)
paper_smoke(nullspace_manip 0)
paper_smoke(learning_comp 0)
paper_smoke(comparison_volume 0)
paper_smoke(bimanual_transfer 100)
paper_smoke(allegro_hand 100)
paper_smoke(nao_com 100)

add_test(NAME paper.report
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_report.sh ${PROJECT_SOURCE_DIR}/scripts/paper/report.py
          ${paper_out})
set_tests_properties(paper.report PROPERTIES LABELS paper TIMEOUT 60 FIXTURES_REQUIRED paper_outputs)
