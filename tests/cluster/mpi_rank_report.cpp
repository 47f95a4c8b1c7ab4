// The smallest MPI program that proves MPI works where it is launched (tests/cluster/sbatch_smoke.sh):
// every rank prints "rank R of S on HOST", and the ranks must agree, through an MPI_Allreduce, that
// their ranks sum to S (S - 1) / 2. Exit status 0 when they do, 1 when they do not.
#include <mpi.h>

#include <cstdio>

int main(int argc, char** argv) {
  MPI_Init(&argc, &argv);
  int rank = 0;
  int size = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &size);
  char host[MPI_MAX_PROCESSOR_NAME] = {};
  int host_length = 0;
  MPI_Get_processor_name(host, &host_length);
  long rank_sum = 0;
  const long own_rank = rank;
  MPI_Allreduce(&own_rank, &rank_sum, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  const long expected_sum = static_cast<long>(size) * (size - 1) / 2;
  std::printf("rank %d of %d on %s, rank sum %ld (expected %ld)\n", rank, size, host, rank_sum, expected_sum);
  MPI_Finalize();
  return rank_sum == expected_sum ? 0 : 1;
}
