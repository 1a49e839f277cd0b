#include "rl/communicator.hpp"

#include <algorithm>
#include <cstdlib>

namespace safehands::rl {

void Communicator::abort(int code) const { std::exit(code); }

void Communicator::average(float* x, size_t n) const {
  if (size() == 1) return;
  sum(x, n);
  for (size_t i = 0; i < n; ++i) x[i] /= float(size());
}

void Communicator::average(double* x, size_t n) const {
  if (size() == 1) return;
  sum(x, n);
  for (size_t i = 0; i < n; ++i) x[i] /= size();
}

double Communicator::average(double x) const {
  average(&x, 1);
  return x;
}

void Communicator::average(std::vector<Eigen::Map<Eigen::VectorXf>>& tensors) const {
  if (size() == 1) return;
  size_t total = 0;
  for (const auto& t : tensors) total += size_t(t.size());
  packed_.resize(total);
  size_t at = 0;
  for (const auto& t : tensors) std::copy_n(t.data(), t.size(), packed_.data() + at), at += size_t(t.size());
  average(packed_.data(), total);
  at = 0;
  for (auto& t : tensors) std::copy_n(packed_.data() + at, t.size(), t.data()), at += size_t(t.size());
}

const Communicator& single_process() {
  static const Communicator alone;
  return alone;
}

}  // namespace safehands::rl
