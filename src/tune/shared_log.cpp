#include "sltune/tune/shared_log.hpp"

#include <exception>

#include "eval/transport.hpp"
#include "sltune/error.hpp"
#include "sltune/eval/cluster.hpp"

namespace sltune::eval::detail {

/// What the optimisers use of an evaluation (what the journal keeps), for pack and unpack.
template <FieldsOf<Evaluation> S, class F>
void fields(S& e, F&& f) {
  f(e.objective), f(e.diverged), f(e.gradient), f(e.constraints), f(e.case_mode_cost), f(e.terms);
  f(e.constraint_gradients), f(e.term_gradients);
}

}  // namespace sltune::eval::detail

namespace sltune::tune {
namespace {

enum Status : char { kNone, kFound, kFailed };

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

/// f() on rank 0; its failure (or none) on every rank, as share_failure.
template <class F>
void on_rank0(F&& f) {
  cluster::Buffer b;
  std::exception_ptr error;
  if (cluster::rank() == 0) {
    try {
      f();
    } catch (...) {
      error = std::current_exception();
    }
    b.put<char>(error ? kFailed : kNone);
    if (error) put_failure(b, error);
  }
  cluster::broadcast(b);
  share_failure(b, error);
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
    if (e != nullptr) {
      b.put<char>(log_->unconfirmed(index));
      eval::detail::pack(b, *e);
    }
  }
  cluster::broadcast(b);
  share_failure(b, error);
  b.pos = 0;
  if (b.get<char>() != kFound) return nullptr;
  unconfirmed_ = b.get<char>() != 0 ? index : 0;
  replayed_ = eval::detail::unpack<eval::Evaluation>(b);
  return &replayed_;
}

void SharedLog::record(int index, int stage, const std::vector<double>& x, bool gradient,
                       const eval::Evaluation& e) {
  on_rank0([&] { log_->record(index, stage, x, gradient, e); });
}

void SharedLog::confirm(int index, const eval::Evaluation& fresh) {
  on_rank0([&] { log_->confirm(index, fresh); });
}

}  // namespace sltune::tune
