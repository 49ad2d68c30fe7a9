#include "sltune/eval/cluster.hpp"

#include <climits>
#include <cmath>
#include <cstdlib>

#include "sltune/error.hpp"

#ifdef SLTUNE_WITH_MPI
#include <mpi.h>
#endif

namespace sltune::cluster {
namespace {

int g_rank = 0, g_size = 1;
const std::atomic<bool>* g_request = nullptr;
std::atomic<bool> g_agreed{false};
long long g_received = 0;

bool requested() { return g_request != nullptr && g_request->load(); }

}  // namespace

int rank() { return g_rank; }
int size() { return g_size; }
void go_local() { g_size = 1; }
void set_stop_request(const std::atomic<bool>* request) { g_request = request; }
const std::atomic<bool>& stop_agreed() { return g_agreed; }
long long bytes_received() { return g_received; }

std::string inject_fault(double& x) {
  static bool fired = false;
  const char* r = std::getenv("SLTUNE_FAULT_RANK");
  if (fired || r == nullptr || *r == '\0' || std::atoi(r) != g_rank) return "";
  fired = true;
  const char* kind = std::getenv("SLTUNE_FAULT");
  const std::string fault = kind != nullptr && *kind != '\0' ? kind : "error";
  if (fault == "abort") std::abort();
  if (fault == "point") {  // this rank's optimiser off rank 0's path by one ulp
    x = std::nextafter(x, INFINITY);
    return "";
  }
  return "injected fault (SLTUNE_FAULT_RANK=" + std::to_string(g_rank) + ")";
}

#ifdef SLTUNE_WITH_MPI

Session::Session(int* argc, char*** argv) {
  int provided = 0;
  MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &g_rank);
  MPI_Comm_size(MPI_COMM_WORLD, &g_size);
  SLTUNE_DEMAND(provided >= MPI_THREAD_FUNNELED);
}

Session::~Session() {
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (!finalized) MPI_Finalize();
}

void abort_all(int code) {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);
}

std::vector<Buffer> allgather(const Buffer& mine, const std::string& failed, int code) {
  Buffer wire;
  wire.put<char>(failed.empty() ? 0 : 1);
  wire.put(code);
  wire.put<char>(requested() ? 1 : 0);
  wire.put(failed);
  wire.bytes.insert(wire.bytes.end(), mine.bytes.begin(), mine.bytes.end());
  std::vector<int> counts(g_size), offsets(g_size);
  SLTUNE_DEMAND(wire.bytes.size() < static_cast<size_t>(INT_MAX));
  const int count = static_cast<int>(wire.bytes.size());
  MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD);
  long long total = 0;
  for (int r = 0; r < g_size; ++r) {
    offsets[r] = static_cast<int>(total);
    total += counts[r];
  }
  SLTUNE_DEMAND(total < INT_MAX);
  std::vector<char> all(static_cast<size_t>(total));
  g_received += total - count;
  MPI_Allgatherv(wire.bytes.data(), count, MPI_CHAR, all.data(), counts.data(), offsets.data(),
                 MPI_CHAR, MPI_COMM_WORLD);
  std::vector<Buffer> out(g_size);
  std::string failure;
  int failure_code = 0;
  for (int r = 0; r < g_size; ++r) {
    Buffer b;
    b.bytes.assign(all.begin() + offsets[r], all.begin() + offsets[r] + counts[r]);
    const bool fail = b.get<char>() != 0;
    const int c = b.get<int>();
    if (b.get<char>() != 0) g_agreed = true;
    const std::string message = b.get_string();
    if (fail && failure.empty()) {
      failure = r == 0 ? message : "rank " + std::to_string(r) + ": " + message;
      failure_code = c;
    }
    out[r].bytes.assign(b.bytes.begin() + static_cast<long>(b.pos), b.bytes.end());
  }
  if (!failure.empty()) throw RankFailure(failure_code, failure);
  return out;
}

void broadcast(Buffer& b) {
  Buffer wire;
  if (g_rank == 0) {
    wire.put<char>(requested() ? 1 : 0);
    wire.bytes.insert(wire.bytes.end(), b.bytes.begin(), b.bytes.end());
  }
  unsigned long long n = wire.bytes.size();
  MPI_Bcast(&n, 1, MPI_UNSIGNED_LONG_LONG, 0, MPI_COMM_WORLD);
  SLTUNE_DEMAND(n < static_cast<unsigned long long>(INT_MAX));
  wire.bytes.resize(n);
  MPI_Bcast(wire.bytes.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  if (g_rank != 0) g_received += static_cast<long long>(n);
  if (wire.get<char>() != 0) g_agreed = true;
  b.bytes.assign(wire.bytes.begin() + 1, wire.bytes.end());
  b.pos = 0;
}

#else

Session::Session(int*, char***) {}
Session::~Session() = default;

void abort_all(int code) { std::_Exit(code); }

std::vector<Buffer> allgather(const Buffer& mine, const std::string& failed, int code) {
  if (!failed.empty()) throw RankFailure(code, failed);
  if (requested()) g_agreed = true;
  return {mine};
}

void broadcast(Buffer& b) {
  if (requested()) g_agreed = true;
  b.pos = 0;
}

#endif

}  // namespace sltune::cluster
