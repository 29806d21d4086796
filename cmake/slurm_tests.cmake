# Tests that need a running Slurm (scripts/slurm-up); label `slurm`, excluded from `make test`.
# Included from the top-level CMakeLists.txt after the `safesac` target is defined:
#   include(cmake/slurm_tests.cmake)
# Run with scripts/ci-slurm, or by hand: scripts/slurm-up && (cd build && ctest -L slurm).
if(SAFESAC_BUILD_TESTS)
  enable_testing()
  get_filename_component(_safesac_repo "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
  add_test(NAME slurm_sweep
    COMMAND bash ${_safesac_repo}/tests/slurm/test_slurm_sweep.sh $<TARGET_FILE:safesac>
    WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  set_tests_properties(slurm_sweep PROPERTIES LABELS slurm TIMEOUT 900)
endif()
