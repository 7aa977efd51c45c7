# cluster: the command's MPI jobs (a WorkQueue over the ranks of mpirun/srun). Built with MPI when it was found
# (STARFIX_MPI), else as the one-process stand-in that recognises no launcher. Only the command links it; the
# libraries take a WorkQueue and never see MPI.
if(STARFIX_MPI)
  starfix_add_library(cluster SOURCES src/mpi_queue.cpp PUBLIC_LINKS starfix::core PRIVATE_LINKS MPI::MPI_CXX NO_INSTALL)
else()
  starfix_add_library(cluster SOURCES src/no_mpi.cpp PUBLIC_LINKS starfix::core NO_INSTALL)
endif()
