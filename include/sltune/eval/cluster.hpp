// The processes of one run (MPI ranks; one process without SLTUNE_WITH_MPI or outside mpirun):
// every rank runs the same program, the Evaluator and compare split their rollouts among them
// and exchange only partial results through the collectives here. Every collective also agrees
// on a stop: a stop asked for on any rank is seen by all at the same collective.
#pragma once

#include <atomic>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

namespace sltune::cluster {

/// Starts MPI (MPI_Init_thread, MPI_THREAD_FUNNELED: only the main thread calls MPI, outside
/// OpenMP regions) for the lifetime of the object; a no-op without SLTUNE_WITH_MPI.
class Session {
 public:
  Session(int* argc, char*** argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

/// This process's rank and the number of ranks sharing the work (0 and 1 when not distributed).
int rank();
int size();
inline bool distributed() { return size() > 1; }
/// Work on this rank only from now on (a command that does not distribute): rank() 0, size() 1.
void go_local();

/// Ends the whole run at once with `code` (MPI_Abort): for an error the other ranks cannot know
/// of, so that none waits for this one forever.
[[noreturn]] void abort_all(int code);

/// The exit code of a run that a failing rank ended.
inline constexpr int kRankFailedExit = 4;

/// A failure every rank knows of (a failing rank's status went round in a collective, or rank
/// 0 shared its own): each rank ends with `exit_code`, rank 0 prints the message.
struct RankFailure : std::runtime_error {
  RankFailure(int exit_code_, const std::string& message)
      : std::runtime_error(message), exit_code(exit_code_) {}
  int exit_code;
};

/// Bytes to exchange: trivially copyable values appended and read back in the same order.
class Buffer {
 public:
  template <class T>
  void put(const T& x) {
    static_assert(std::is_trivially_copyable_v<T>);
    const char* p = reinterpret_cast<const char*>(&x);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put(const std::string& s) {
    put(s.size());
    bytes.insert(bytes.end(), s.begin(), s.end());
  }
  void put_array(const double* x, size_t n) {
    const char* p = reinterpret_cast<const char*>(x);
    bytes.insert(bytes.end(), p, p + n * sizeof(double));
  }
  void get_array(double* x, size_t n) {
    std::memcpy(x, bytes.data() + pos, n * sizeof(double));
    pos += n * sizeof(double);
  }
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T x;
    std::memcpy(&x, bytes.data() + pos, sizeof(T));
    pos += sizeof(T);
    return x;
  }
  std::string get_string() {
    const auto n = get<size_t>();
    std::string s(bytes.data() + pos, n);
    pos += n;
    return s;
  }
  bool done() const { return pos == bytes.size(); }

  std::vector<char> bytes;
  size_t pos = 0;
};

/// Every rank's `mine`, in rank order, on every rank. Throws RankFailure on every rank when a
/// rank reported a failure with `failed` (the first one's message, prefixed with its rank unless
/// it is rank 0, and its `code`).
std::vector<Buffer> allgather(const Buffer& mine, const std::string& failed = "",
                              int code = kRankFailedExit);
/// Rank 0's `b` on every rank.
void broadcast(Buffer& b);

/// Bytes this rank has received in collectives so far (what an evaluation costs on the wire).
long long bytes_received();

/// The stop requests of this rank (e.g. set by a signal handler), and the stop every rank agreed
/// on at the last collective: pass stop_agreed() to tune() so that all ranks stop together.
void set_stop_request(const std::atomic<bool>* request);
const std::atomic<bool>& stop_agreed();

/// The fault a test injects, once per process, at the first evaluation whose first design value
/// is `x`: SLTUNE_FAULT_RANK=R makes rank R's fail (returns why: "error", the default), abort
/// the process (SLTUNE_FAULT=abort) or ask for a point one ulp off rank 0's (SLTUNE_FAULT=point:
/// `x` moved). "" when none here (or already injected).
std::string inject_fault(double& x);

}  // namespace sltune::cluster
