# MPI jobs (built with MPI only): outputs on 3 ranks as one process's, and a killed job resumed on another rank count.
add_test(NAME cluster.mpi_jobs
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/mpi_jobs.sh $<TARGET_FILE:starfix> ${CMAKE_BINARY_DIR}/cluster_test)
# COST: the longest test starts first, beside the others (ctest -j runs the costliest first; a clean clone has no
# timings yet, and run last it would run alone).
set_tests_properties(cluster.mpi_jobs PROPERTIES PASS_REGULAR_EXPRESSION "resumed on 3 ranks alike" TIMEOUT 900
  COST 1000)
