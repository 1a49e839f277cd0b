#pragma once
// The ranks of a data-parallel run (MPI, rl/mpi_communicator.hpp) as the learner sees them: each
// rank steps its own envs, and every quantity an update computes over the batch (gradients,
// normaliser and advantage statistics, surrogates, KL, episode statistics) is summed over the
// ranks, so that every rank takes the same step from the same numbers. The base class is one
// process alone: every reduction is the identity, and a run is exactly a run without ranks.
#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace safehands::rl {

class Communicator {
 public:
  virtual ~Communicator() = default;
  virtual int rank() const { return 0; }
  virtual int size() const { return 1; }
  // In place, element by element, the sum over the ranks; every rank ends with the same bits.
  virtual void sum(double* x, size_t n) const { (void)x, (void)n; }
  virtual void sum(float* x, size_t n) const { (void)x, (void)n; }
  // Rank `root`'s bytes on every rank (resized to them).
  virtual void broadcast(std::vector<std::uint8_t>& bytes, int root = 0) const { (void)bytes, (void)root; }
  // Every rank's bytes, in rank order, on rank 0 (the other ranks get an empty list).
  virtual std::vector<std::vector<std::uint8_t>> gather(const std::vector<std::uint8_t>& bytes) const {
    return {bytes};
  }
  // Ends every rank of the job at once (a rank that fails must not leave the others waiting in
  // a collective); alone, it is std::exit.
  [[noreturn]] virtual void abort(int code) const;

  // The mean over the ranks, in place (the sum divided by the rank count; alone, untouched).
  void average(float* x, size_t n) const;
  void average(double* x, size_t n) const;
  double average(double x) const;
  // The mean of a set of tensors (a network's gradients), as one reduction.
  void average(std::vector<Eigen::Map<Eigen::VectorXf>>& tensors) const;

 private:
  mutable std::vector<float> packed_;  // average()'s tensors side by side, kept between calls
};

// The communicator of a process that runs alone.
const Communicator& single_process();

}  // namespace safehands::rl
