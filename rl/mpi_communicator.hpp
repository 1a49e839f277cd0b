#pragma once
// The ranks of an `mpirun -np R safehands train ...` job (OpenMPI). Sums are reduced to rank 0
// in MPI's reduction and broadcast from it, so every rank holds the same bits whatever
// algorithm MPI picks for the reduction; the counters say what the reductions cost.
#include <string>

#include "rl/communicator.hpp"

namespace safehands::rl {

// Whether this process was started by mpirun (OpenMPI's or a PMI launcher's rank variables).
bool launched_by_mpi();

class MpiCommunicator final : public Communicator {
 public:
  MpiCommunicator();  // MPI_Init (funneled: only the main thread calls MPI)
  ~MpiCommunicator() override;  // MPI_Finalize
  MpiCommunicator(const MpiCommunicator&) = delete;
  MpiCommunicator& operator=(const MpiCommunicator&) = delete;

  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void sum(double* x, size_t n) const override;
  void sum(float* x, size_t n) const override;
  void broadcast(std::vector<std::uint8_t>& bytes, int root = 0) const override;
  std::vector<std::vector<std::uint8_t>> gather(const std::vector<std::uint8_t>& bytes) const override;
  [[noreturn]] void abort(int code) const override;  // MPI_Abort
  std::string host() const;  // this rank's processor name

  // What the sums have moved and cost so far, on this rank.
  mutable double reduced_bytes = 0, reduce_seconds = 0;
  mutable long reductions = 0;

 private:
  int rank_ = 0, size_ = 1;
};

}  // namespace safehands::rl
