#include "rl/mpi_communicator.hpp"

#include <mpi.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <stdexcept>

namespace safehands::rl {

namespace {
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) {
    char text[MPI_MAX_ERROR_STRING];
    int len = 0;
    MPI_Error_string(rc, text, &len);
    throw std::runtime_error(std::string(what) + " failed: " + std::string(text, size_t(len)));
  }
}

template <class T>
void reduce_and_broadcast(T* x, size_t n, MPI_Datatype type, int rank, double& bytes, double& seconds, long& count) {
  const auto t0 = std::chrono::steady_clock::now();
  constexpr size_t kChunk = size_t(1) << 30;  // MPI counts are int
  for (size_t at = 0; at < n; at += kChunk) {
    const int m = int(std::min(kChunk, n - at));
    check(MPI_Reduce(rank == 0 ? MPI_IN_PLACE : x + at, x + at, m, type, MPI_SUM, 0, MPI_COMM_WORLD), "MPI_Reduce");
    check(MPI_Bcast(x + at, m, type, 0, MPI_COMM_WORLD), "MPI_Bcast");
  }
  bytes += double(n) * sizeof(T);
  seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  ++count;
}
}  // namespace

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

MpiCommunicator::MpiCommunicator() {
  int provided = 0;
  check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiCommunicator::~MpiCommunicator() { MPI_Finalize(); }

void MpiCommunicator::sum(double* x, size_t n) const {
  if (size_ > 1) reduce_and_broadcast(x, n, MPI_DOUBLE, rank_, reduced_bytes, reduce_seconds, reductions);
}
void MpiCommunicator::sum(float* x, size_t n) const {
  if (size_ > 1) reduce_and_broadcast(x, n, MPI_FLOAT, rank_, reduced_bytes, reduce_seconds, reductions);
}

void MpiCommunicator::broadcast(std::vector<std::uint8_t>& bytes, int root) const {
  std::uint64_t n = bytes.size();
  check(MPI_Bcast(&n, 1, MPI_UINT64_T, root, MPI_COMM_WORLD), "MPI_Bcast");
  bytes.resize(n);
  constexpr std::uint64_t kChunk = std::uint64_t(1) << 30;
  for (std::uint64_t at = 0; at < n; at += kChunk)
    check(MPI_Bcast(bytes.data() + at, int(std::min(kChunk, n - at)), MPI_BYTE, root, MPI_COMM_WORLD), "MPI_Bcast");
}

std::vector<std::vector<std::uint8_t>> MpiCommunicator::gather(const std::vector<std::uint8_t>& bytes) const {
  // rank 0 receives each rank's bytes in turn (checkpoints: a few MB per rank, seldom)
  std::vector<std::vector<std::uint8_t>> out;
  if (rank_ != 0) {
    const std::uint64_t n = bytes.size();
    if (n > std::uint64_t(INT_MAX)) throw std::runtime_error("a rank's checkpoint section exceeds 2 GiB");
    check(MPI_Send(&n, 1, MPI_UINT64_T, 0, 0, MPI_COMM_WORLD), "MPI_Send");
    check(MPI_Send(bytes.data(), int(n), MPI_BYTE, 0, 1, MPI_COMM_WORLD), "MPI_Send");
    return out;
  }
  out.push_back(bytes);
  for (int r = 1; r < size_; ++r) {
    std::uint64_t n = 0;
    check(MPI_Recv(&n, 1, MPI_UINT64_T, r, 0, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
    std::vector<std::uint8_t> b(n);
    check(MPI_Recv(b.data(), int(n), MPI_BYTE, r, 1, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
    out.push_back(std::move(b));
  }
  return out;
}

void MpiCommunicator::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);
}

std::string MpiCommunicator::host() const {
  char name[MPI_MAX_PROCESSOR_NAME];
  int len = 0;
  MPI_Get_processor_name(name, &len);
  return std::string(name, size_t(len));
}

}  // namespace safehands::rl
