#include "solver/parallel/communicator.hpp"

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef IBDEM_HAVE_MPI
#include <mpi.h>
#endif

namespace ibdem::parallel {

namespace {

bool g_started = false;  // this process called MPI_Init_thread (a Session of a launched process)

#ifdef IBDEM_HAVE_MPI
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

int count_of(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("MPI: a message of " + std::to_string(n) + " values is too long");
  return static_cast<int>(n);
}
#endif

// Every rank's process id and host, by rank (learn_peers); written once before any signal handler
// reads them.
std::vector<long> g_peer_pids;
std::vector<double> g_peer_hosts;
// This rank (-1: peers not known, or this rank has left the run and is finalising MPI: a peer gone
// then has left too, and is no loss). Read by signal handlers.
std::atomic<int> g_peer_me{-1};
static_assert(std::atomic<int>::is_always_lock_free);

// The host name folded to 52 bits (exact in a double): ranks on one host share it.
double host_key() {
  char name[256] = {};
  ::gethostname(name, sizeof name - 1);
  std::uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (const char* c = name; *c != '\0'; ++c) h = (h ^ static_cast<unsigned char>(*c)) * 1099511628211ULL;
  return static_cast<double>(h & ((std::uint64_t{1} << 52) - 1));
}

// Whether process `pid` of this host is gone: no such process, or a zombie not yet reaped
// (async-signal-safe: kill, open, read, close).
bool process_gone(long pid) {
  if (::kill(static_cast<pid_t>(pid), 0) == -1 && errno == ESRCH) return true;
  char path[40] = "/proc/";
  char digits[24];
  int n = 0;
  for (long v = pid; v > 0 && n < 23; v /= 10) digits[n++] = static_cast<char>('0' + v % 10);
  int at = 6;
  while (n > 0) path[at++] = digits[--n];
  for (const char* t = "/stat"; *t != '\0'; ++t) path[at++] = *t;
  path[at] = '\0';
  const int fd = ::open(path, O_RDONLY);
  if (fd < 0) return errno == ENOENT;
  char buf[512];
  const ssize_t got = ::read(fd, buf, sizeof buf - 1);
  ::close(fd);
  if (got <= 0) return false;
  // "pid (comm) S ...": the state follows the last ')'.
  ssize_t close_paren = -1;
  for (ssize_t i = 0; i < got; ++i)
    if (buf[i] == ')') close_paren = i;
  if (close_paren < 0 || close_paren + 2 >= got) return false;
  const char state = buf[close_paren + 2];
  return state == 'Z' || state == 'X';
}

}  // namespace

bool built_with_mpi() {
#ifdef IBDEM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

Session::Session(int& argc, char**& argv) {
#ifdef IBDEM_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  g_started = true;
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
  // Every rank passes here before MPI_Finalize lets any of them exit, so a rank that a peer's
  // exit code brings mpirun's SIGTERM to does not take that peer for lost.
  g_peer_me.store(-1);
#ifdef IBDEM_HAVE_MPI
  if (g_started) MPI_Finalize();
  g_started = false;
#endif
}

int rank() {
#ifdef IBDEM_HAVE_MPI
  if (g_started) {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
  }
#endif
  return 0;
}

int size() {
#ifdef IBDEM_HAVE_MPI
  if (g_started) {
    int n = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &n);
    return n;
  }
#endif
  return 1;
}

#ifdef IBDEM_HAVE_MPI
struct Exchange::Requests {
  std::vector<MPI_Request> r;
};
#else
struct Exchange::Requests {};
#endif

Exchange::Exchange() : requests_(std::make_unique<Requests>()) {}

Exchange::~Exchange() {
  try {
    wait();
  } catch (...) {
    abort_all(70);
  }
}

void Exchange::send(int to, int tag, const double* data, std::size_t n) {
#ifdef IBDEM_HAVE_MPI
  if (!g_started) throw std::logic_error("parallel::Exchange: MPI is not running");
  requests_->r.emplace_back();
  check(MPI_Isend(data, count_of(n), MPI_DOUBLE, to, tag, MPI_COMM_WORLD, &requests_->r.back()), "MPI_Isend");
#else
  (void)to, (void)tag, (void)data, (void)n;
  throw std::logic_error("parallel::Exchange: built without MPI");
#endif
}

void Exchange::receive(int from, int tag, double* data, std::size_t n) {
#ifdef IBDEM_HAVE_MPI
  if (!g_started) throw std::logic_error("parallel::Exchange: MPI is not running");
  requests_->r.emplace_back();
  check(MPI_Irecv(data, count_of(n), MPI_DOUBLE, from, tag, MPI_COMM_WORLD, &requests_->r.back()), "MPI_Irecv");
#else
  (void)from, (void)tag, (void)data, (void)n;
  throw std::logic_error("parallel::Exchange: built without MPI");
#endif
}

void Exchange::wait() {
#ifdef IBDEM_HAVE_MPI
  if (requests_->r.empty()) return;
  check(MPI_Waitall(static_cast<int>(requests_->r.size()), requests_->r.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
  requests_->r.clear();
#endif
}

bool Exchange::test() {
#ifdef IBDEM_HAVE_MPI
  if (requests_->r.empty()) return true;
  int done = 0;
  check(MPI_Testall(static_cast<int>(requests_->r.size()), requests_->r.data(), &done, MPI_STATUSES_IGNORE),
        "MPI_Testall");
  if (done) requests_->r.clear();
  return done != 0;
#else
  return true;
#endif
}

int broadcast_from_root(int value) {
#ifdef IBDEM_HAVE_MPI
  if (g_started) check(MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
#endif
  return value;
}

void all_gather(const std::vector<double>& mine, std::vector<std::vector<double>>& all) {
  const int n = size();
  all.resize(static_cast<std::size_t>(n));
  if (n == 1) {
    all[0] = mine;
    return;
  }
#ifdef IBDEM_HAVE_MPI
  const int count = count_of(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(n)), displs(static_cast<std::size_t>(n), 0);
  check(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
  std::size_t total = 0;
  for (int r = 0; r < n; ++r) {
    displs[r] = count_of(total);
    total += static_cast<std::size_t>(counts[r]);
  }
  std::vector<double> flat(total);
  check(MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, flat.data(), counts.data(), displs.data(), MPI_DOUBLE,
                       MPI_COMM_WORLD),
        "MPI_Allgatherv");
  for (int r = 0; r < n; ++r)
    all[r].assign(flat.begin() + displs[r], flat.begin() + displs[r] + counts[r]);
#endif
}

void learn_peers() {
  if (size() == 1) return;
  std::vector<std::vector<double>> all;
  all_gather({static_cast<double>(::getpid()), host_key()}, all);
  std::vector<long> pids(all.size());
  std::vector<double> hosts(all.size());
  for (std::size_t r = 0; r < all.size(); ++r) {
    pids[r] = static_cast<long>(all[r].at(0));
    hosts[r] = all[r].at(1);
  }
  g_peer_pids = std::move(pids);
  g_peer_hosts = std::move(hosts);
  g_peer_me.store(rank());
}

int known_peers() { return g_peer_me.load() < 0 ? 0 : static_cast<int>(g_peer_pids.size()); }

int lost_rank() {
  const int me = g_peer_me.load();
  if (me < 0) return -1;
  for (std::size_t r = 0; r < g_peer_pids.size(); ++r)
    if (static_cast<int>(r) != me && g_peer_hosts[r] == g_peer_hosts[me] && process_gone(g_peer_pids[r]))
      return static_cast<int>(r);
  return -1;
}

bool reports_loss() {
  const int me = g_peer_me.load();
  if (me < 0) return false;
  for (int r = 0; r < me; ++r)
    if (g_peer_hosts[r] == g_peer_hosts[me] && !process_gone(g_peer_pids[r])) return false;
  return true;
}

void abort_all(int code) {
#ifdef IBDEM_HAVE_MPI
  if (g_started) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace ibdem::parallel
