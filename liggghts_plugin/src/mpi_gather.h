// Collective helpers shared by the styles: every rank's doubles gathered on
// rank 0 (in rank order), or on every rank.
#ifndef LIGGFOAM_MPI_GATHER_H
#define LIGGFOAM_MPI_GATHER_H

#include <mpi.h>

#include <vector>

namespace liggfoam {

// Into `all` on rank 0: the concatenation of `local` over ranks 0..n-1
// (its storage reused); elsewhere left empty.
inline void gather_on_root(const std::vector<double> &local, MPI_Comm world, std::vector<double> &all) {
  int rank = 0, nprocs = 1;
  MPI_Comm_rank(world, &rank);
  MPI_Comm_size(world, &nprocs);
  all.clear();
  if (nprocs == 1) {
    all = local;
    return;
  }
  int n = static_cast<int>(local.size());
  std::vector<int> counts(nprocs), displs(nprocs, 0);
  MPI_Gather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, world);
  if (rank == 0) {
    for (int p = 1; p < nprocs; ++p) displs[p] = displs[p - 1] + counts[p - 1];
    all.resize(displs.back() + counts.back());
  }
  MPI_Gatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, 0, world);
}

// On rank 0: the concatenation of `local` over ranks 0..n-1; elsewhere empty.
inline std::vector<double> gather_on_root(const std::vector<double> &local, MPI_Comm world) {
  std::vector<double> all;
  gather_on_root(local, world, all);
  return all;
}

// On every rank: the concatenation of `local` over ranks 0..n-1.
inline std::vector<double> gather_on_all(const std::vector<double> &local, MPI_Comm world) {
  int nprocs = 1;
  MPI_Comm_size(world, &nprocs);
  int n = static_cast<int>(local.size());
  std::vector<int> counts(nprocs), displs(nprocs, 0);
  MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, world);
  for (int p = 1; p < nprocs; ++p) displs[p] = displs[p - 1] + counts[p - 1];
  std::vector<double> all(displs.back() + counts.back());
  MPI_Allgatherv(local.data(), n, MPI_DOUBLE, all.data(), counts.data(), displs.data(), MPI_DOUBLE, world);
  return all;
}

}  // namespace liggfoam

#endif
