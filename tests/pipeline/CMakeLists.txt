# The transfer pipeline (scripts/transfer.sh) on the built tools, checking its outcome.
add_test(NAME pipeline.transfer
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_transfer.sh ${PROJECT_BINARY_DIR}/tools
          ${CMAKE_CURRENT_BINARY_DIR}/transfer)
set_tests_properties(pipeline.transfer PROPERTIES LABELS pipeline TIMEOUT 600)

# The posture search (scripts/posture-search.sh) with 100 postures per case: a better posture found in both.
add_test(NAME pipeline.posture_search
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_posture_search.sh ${PROJECT_BINARY_DIR}/tools
          ${CMAKE_CURRENT_BINARY_DIR}/posture-search)
set_tests_properties(pipeline.posture_search PROPERTIES LABELS pipeline TIMEOUT 300)
