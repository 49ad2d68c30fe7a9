#include "sltune/tune/shared_log.hpp"

#include <exception>

#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"

namespace sltune::tune {
namespace {

enum Status : char { kNone, kFound, kFailed };

void put(cluster::Buffer& b, const std::vector<double>& v) {
  b.put(v.size());
  b.put_array(v.data(), v.size());
}
std::vector<double> get(cluster::Buffer& b) {
  std::vector<double> v(b.get<size_t>());
  b.get_array(v.data(), v.size());
  return v;
}
void put(cluster::Buffer& b, const std::vector<std::vector<double>>& m) {
  b.put(m.size());
  for (const auto& v : m) put(b, v);
}
std::vector<std::vector<double>> get_matrix(cluster::Buffer& b) {
  std::vector<std::vector<double>> m(b.get<size_t>());
  for (auto& v : m) v = get(b);
  return m;
}

/// What the optimisers use of an evaluation (what the journal keeps).
void put(cluster::Buffer& b, const eval::Evaluation& e) {
  b.put(e.objective);
  b.put(e.diverged);
  for (const auto* v : {&e.gradient, &e.constraints, &e.case_mode_cost, &e.terms}) put(b, *v);
  for (const auto* m : {&e.constraint_gradients, &e.term_gradients}) put(b, *m);
}
eval::Evaluation get_evaluation(cluster::Buffer& b) {
  eval::Evaluation e;
  e.objective = b.get<double>();
  e.diverged = b.get<int>();
  for (auto* v : {&e.gradient, &e.constraints, &e.case_mode_cost, &e.terms}) *v = get(b);
  for (auto* m : {&e.constraint_gradients, &e.term_gradients}) *m = get_matrix(b);
  return e;
}

int exit_code_of(const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const IoError&) {
    return 3;
  } catch (...) {
    return 2;
  }
}

/// Rank 0's failure (or none) on every rank: rethrown on rank 0, a RankFailure on the others.
void share_failure(cluster::Buffer& b, const std::exception_ptr& error) {
  const char status = b.get<char>();
  if (status != kFailed) return;
  const int code = b.get<int>();
  const std::string message = b.get_string();
  if (error) std::rethrow_exception(error);
  throw cluster::RankFailure(code, message);
}

void put_failure(cluster::Buffer& b, const std::exception_ptr& error) {
  try {
    std::rethrow_exception(error);
  } catch (const std::exception& e) {
    b.put(exit_code_of(error));
    b.put(std::string(e.what()));
  }
}

}  // namespace

const eval::Evaluation* SharedLog::replay(int index, const std::vector<double>& x, bool gradient) {
  cluster::Buffer b;
  std::exception_ptr error;
  if (cluster::rank() == 0) {
    const eval::Evaluation* e = nullptr;
    try {
      e = log_->replay(index, x, gradient);
    } catch (...) {
      error = std::current_exception();
    }
    b.put<char>(error ? kFailed : e != nullptr ? kFound : kNone);
    if (error) put_failure(b, error);
    if (e != nullptr) put(b, *e);
  }
  cluster::broadcast(b);
  share_failure(b, error);
  b.pos = 0;
  if (b.get<char>() != kFound) return nullptr;
  replayed_ = get_evaluation(b);
  return &replayed_;
}

void SharedLog::record(int index, int stage, const std::vector<double>& x, bool gradient,
                       const eval::Evaluation& e) {
  cluster::Buffer b;
  std::exception_ptr error;
  if (cluster::rank() == 0) {
    try {
      log_->record(index, stage, x, gradient, e);
    } catch (...) {
      error = std::current_exception();
    }
    b.put<char>(error ? kFailed : kNone);
    if (error) put_failure(b, error);
  }
  cluster::broadcast(b);
  share_failure(b, error);
}

}  // namespace sltune::tune
